// SPDX-License-Identifier: AGPL-3.0-or-later
// libFuzzer target: any bytes as a ParaView preset (--tf FILE.json). Bad input may only ever
// throw std::runtime_error or std::invalid_argument; anything else (a crash, a sanitizer
// report, another exception, a hang) is a finding. A preset that parses must give colours
// and opacities within [0, 1] everywhere.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string_view>

#include "io/transfer_function_json.h"

namespace {

bool inUnit(double v) { return v >= 0.0 && v <= 1.0; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const tet::TransferFunction tf = tet::parseTransferFunctionJson(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
    const auto& knots = tf.breakpoints();
    const double lo = knots.front(), hi = knots.back();
    for (int i = -2; i <= 66; ++i) {
      const double f = i / 64.0, s = lo * (1.0 - f) + hi * f;
      if (!std::isfinite(s)) continue;  // knots near ±DBL_MAX: the probe itself overflows
      const glm::dvec3 c = tf.color(s);
      if (!inUnit(c.r) || !inUnit(c.g) || !inUnit(c.b) || !inUnit(tf.opacity(s))) std::abort();
    }
    if (!inUnit(tf.maxOpacity(lo, hi))) std::abort();
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
