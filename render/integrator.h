// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string_view>
#include <variant>

#include "mesh/enum_names.h"
#include "render/exact_integrator.h"
#include "render/preintegrated_integrator.h"
#include "render/segment.h"
#include "render/segment_radiance.h"
#include "render/special_functions.h"
#include "render/transfer_function.h"

namespace tet {

enum class IntegratorKind { kSamples, kExact, kPreintegrated };
/// The one name table of IntegratorKind.
inline constexpr EnumName<IntegratorKind> kIntegratorNames[] = {
    {IntegratorKind::kSamples, "samples"},
    {IntegratorKind::kExact, "exact"},
    {IntegratorKind::kPreintegrated, "preintegrated"}};
inline std::optional<IntegratorKind> parseIntegratorKind(std::string_view name) {
  return parseEnum<IntegratorKind>(kIntegratorNames, name);
}
inline const char* integratorName(IntegratorKind kind) {
  return enumName<IntegratorKind>(kIntegratorNames, kind);
}

/// Choice and parameters of an integrator.
struct IntegratorSettings {
  /// The default is the reference integrator (`exact`).
  IntegratorKind kind = IntegratorKind::kExact;
  int samples = 8;            ///< `samples`: samples per segment
  double unitDistance = 1.0;  ///< docs/conventions.md §5: σ = α / unitDistance, world length
  int tableSize = 128;        ///< `preintegrated`: scalar nodes per table axis
  bool operator==(const IntegratorSettings&) const = default;
};

/// The seed paper's integrator (§2.4.1): the segment is cut into N equal pieces; each
/// piece takes the colour and extinction of its entry point ("each segment is assumed to
/// have a uniform color, which is the color of p_entry") and is integrated exactly as a
/// homogeneous slab, 1 − exp(−σΔ). First-order accurate in 1/N.
class SamplingIntegrator {
 public:
  SamplingIntegrator(const TransferFunction& tf, double unitDistance, int samples);
  /// Per ray: the knot segments of the last lookups (TransferFunction's values, found
  /// without a search while the scalar stays in them).
  struct Cursor {
    uint32_t color = 0, opacity = 0;
  };
  SegmentRadiance integrate(const Segment& seg) const;
  /// Samples per crossing (N), the transfer function, 1 / unit distance.
  int samples() const { return m_samples; }
  const TransferFunction& transferFunction() const { return *m_tf; }
  double inverseUnit() const { return m_invUnit; }
  /// The same, bit for bit, starting the lookups from `cursor` and updating it. One sample
  /// (N = 1, the cheapest setting) is inline.
  SegmentRadiance integrate(const Segment& seg, Cursor& cursor) const {
    if (m_samples != 1) return integrateSamples(seg, cursor);
    SegmentRadiance out;
    const double piece = seg.length();
    if (piece > 0.0) addSample(out, sampleScalar(seg, 0), piece, cursor);
    return out;
  }

 private:
  SegmentRadiance integrateSamples(const Segment& seg, Cursor& cursor) const;
  // Sample k's scalar: the entry's own for k = 0 (unless the scalars are not finite), else
  // linear between entry and exit.
  double sampleScalar(const Segment& seg, int k) const {
    return k == 0 && std::isfinite(seg.sExit - seg.sEnter)
               ? seg.sEnter
               : seg.sEnter + (seg.sExit - seg.sEnter) * (double(k) / m_samples);
  }
  // Composites one piece of length `piece` at scalar s behind `out`: a homogeneous slab,
  // 1 − exp(−σΔ) to a few ulp, inline (render/special_functions.h; a libm expm1 call was
  // an eighth of a `samples --samples 1` frame on wave_64).
  void addSample(SegmentRadiance& out, double s, double piece, Cursor& cursor) const {
    const double alpha = m_tf->opacityFrom(s, cursor.opacity);
    if (alpha <= 0.0) return;
    const double opacity = expDecay(alpha * m_invUnit * piece).opacity;
    out.color += out.transmittance * opacity * m_tf->colorFrom(s, cursor.color);
    out.transmittance *= 1.0 - opacity;
  }

  const TransferFunction* m_tf;
  double m_invUnit;
  int m_samples;
};

/// One integrator of any kind, chosen at run time. The renderer dispatches on it once per
/// image (std::visit outside the pixel loop), never per sample.
using Integrator = std::variant<SamplingIntegrator, ExactIntegrator, PreintegratedIntegrator>;

/// Builds the integrator (tables included: that is "prepare" time). Throws
/// std::invalid_argument on bad settings. `tf` must outlive the result.
Integrator makeIntegrator(const IntegratorSettings& settings, const TransferFunction& tf);

}  // namespace tet
