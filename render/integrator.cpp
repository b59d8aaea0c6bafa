// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/integrator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tet {
namespace {

// TransferFunction's piecewise-linear lookup (the same operations, so the same values),
// starting from the knot segment the last lookup of this ray used: along a ray the scalar
// is continuous, so the next lookup is almost always in the same segment, and a compare
// against its ends replaces the binary search. `hint` is upper_bound's answer: the first
// knot above s.
template <class Knot, class Value>
Value lookupFrom(const std::vector<Knot>& knots, double s, Value Knot::*value, uint32_t& hint) {
  if (!(s > knots.front().s)) return knots.front().*value;
  if (!(s < knots.back().s)) return knots.back().*value;
  size_t hi = hint;
  if (!(hi > 0 && hi < knots.size() && knots[hi - 1].s <= s && s < knots[hi].s)) {
    hi = size_t(std::upper_bound(knots.begin(), knots.end(), s,
                                 [](double v, const Knot& k) { return v < k.s; }) -
                knots.begin());
    hint = uint32_t(hi);
  }
  const Knot& a = knots[hi - 1];
  const Knot& b = knots[hi];
  const double w = (s - a.s) / (b.s - a.s);
  return a.*value + w * (b.*value - a.*value);
}

}  // namespace

SamplingIntegrator::SamplingIntegrator(const TransferFunction& tf, double unitDistance, int samples)
    : m_tf(&tf), m_invUnit(1.0 / unitDistance), m_samples(samples) {
  if (!(unitDistance > 0.0) || !std::isfinite(unitDistance)) {
    std::ostringstream msg;
    msg << "unit distance " << unitDistance << " must be positive";
    throw std::invalid_argument(msg.str());
  }
  if (samples < 1 || samples > 1 << 20) {
    std::ostringstream msg;
    msg << "samples per tetrahedron " << samples << " is out of range (1..1048576)";
    throw std::invalid_argument(msg.str());
  }
}

SegmentRadiance SamplingIntegrator::integrate(const Segment& seg) const {
  Cursor fresh;
  return integrate(seg, fresh);
}

SegmentRadiance SamplingIntegrator::integrate(const Segment& seg, Cursor& cursor) const {
  // (x / 1 and x + (finite)·0 are exact: the divisions are skipped where they change
  // nothing.)
  const double piece = m_samples == 1 ? seg.length() : seg.length() / m_samples;
  SegmentRadiance out;
  if (!(piece > 0.0)) return out;
  const auto& opacityKnots = m_tf->opacityKnots();
  const auto& colorKnots = m_tf->colorKnots();
  for (int k = 0; k < m_samples; ++k) {
    const double s =
        k == 0 && std::isfinite(seg.sExit - seg.sEnter)
            ? seg.sEnter
            : seg.sEnter + (seg.sExit - seg.sEnter) * (double(k) / m_samples);
    const double alpha = lookupFrom(opacityKnots, s, &OpacityKnot::alpha, cursor.opacity);
    if (alpha <= 0.0) continue;
    const double opacity = -std::expm1(-alpha * m_invUnit * piece);
    out.color += out.transmittance * opacity * lookupFrom(colorKnots, s, &ColorKnot::rgb, cursor.color);
    out.transmittance *= 1.0 - opacity;
  }
  return out;
}

Integrator makeIntegrator(const IntegratorSettings& settings, const TransferFunction& tf) {
  switch (settings.kind) {
    case IntegratorKind::kSamples:
      return SamplingIntegrator(tf, settings.unitDistance, settings.samples);
    case IntegratorKind::kExact:
      return ExactIntegrator(tf, settings.unitDistance);
    case IntegratorKind::kPreintegrated:
      return PreintegratedIntegrator(tf, settings.unitDistance, settings.tableSize);
    default:
      break;
  }
  throw std::invalid_argument(std::string("integrator '") + integratorName(settings.kind) +
                              "' is not available in this build");
}

}  // namespace tet
