// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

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
  /// The same, bit for bit, starting the lookups from `cursor` and updating it.
  SegmentRadiance integrate(const Segment& seg, Cursor& cursor) const;

 private:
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
