// SPDX-License-Identifier: AGPL-3.0-or-later
// libFuzzer target for the surface readers (OFF, STL, PLY, .poly, .smesh). The first byte
// picks the format (mod 5); for .poly/.smesh a NUL byte may separate a separate .node
// file from the rest. Any input must give a surface or a std::runtime_error.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "io/surface_files.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const auto format = static_cast<tet::SurfaceFormat>(data[0] % 5);
  std::string_view body(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string_view node;
  if (format == tet::SurfaceFormat::kPoly || format == tet::SurfaceFormat::kSmesh) {
    if (const size_t nul = body.find('\0'); nul != std::string_view::npos) {
      node = body.substr(nul + 1);
      body = body.substr(0, nul);
    }
  }
  try {
    const tet::Surface s = tet::parseSurface(body, format, "fuzz", node);
    (void)s.triangles().size();
    (void)tet::nonManifoldEdges(s.triangles()).size();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
