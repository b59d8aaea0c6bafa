// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/integrator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tet {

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

SegmentRadiance SamplingIntegrator::integrateSamples(const Segment& seg, Cursor& cursor) const {
  // (x + (finite)·0 is exact: the entry's sample skips it.)
  const double piece = seg.length() / m_samples;
  SegmentRadiance out;
  if (!(piece > 0.0)) return out;
  for (int k = 0; k < m_samples; ++k) addSample(out, sampleScalar(seg, k), piece, cursor);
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
  throw std::logic_error("makeIntegrator: no integrator " + std::to_string(int(settings.kind)));
}

}  // namespace tet
