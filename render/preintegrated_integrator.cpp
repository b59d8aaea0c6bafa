// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/preintegrated_integrator.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tet {
namespace {

constexpr int kLevels = PreintegratedIntegrator::kLengthLevels;

// The length coordinate v = 1 − 1/√(1 + L/u) ∈ [0, 1) and its inverse. The ends stand for
// the thin limit and the thick one (approached like 1/L when the front is opaque, like
// 1/√L when the extinction rises from zero at the front: both smooth in v).
double lengthCoordinate(double length, double unit) {
  return 1.0 - 1.0 / std::sqrt(1.0 + length / unit);
}
double levelLength(double v, double unit) {
  if (v <= 0.0) return 1e-6 * unit;
  if (v >= 1.0) return 1e6 * unit;
  const double w = 1.0 / (1.0 - v);
  return unit * (w * w - 1.0);
}

}  // namespace

PreintegratedIntegrator::PreintegratedIntegrator(const TransferFunction& tf, double unitDistance,
                                                 int tableSize)
    : m_exact(tf, unitDistance),
      m_size(tableSize),
      m_last(tableSize - 1),
      m_unit(unitDistance),
      m_invUnit(float(1.0 / unitDistance)) {
  if (tableSize < 2 || tableSize > kMaxTableSize) {
    std::ostringstream msg;
    msg << "pre-integration table size " << tableSize << " is out of range (2.." << kMaxTableSize
        << ")";
    throw std::invalid_argument(msg.str());
  }
  // Level k (1 <= k <= kLevels − 2) starts where fm = k: 1 − 1/√(1 + L/u) = k/(kLevels − 1),
  // i.e. at L = u·(w² − 1) with w = (kLevels − 1)/(kLevels − 1 − k). Bin the starts' float
  // bit patterns into cells (see LevelCell).
  if (!(unitDistance >= 1e-30 && unitDistance <= 1e30)) {
    std::ostringstream msg;
    msg << "unit distance " << unitDistance
        << " is outside the range of the pre-integration tables (1e-30..1e30)";
    throw std::invalid_argument(msg.str());
  }
  std::vector<uint32_t> starts;
  for (int k = 1; k <= kLevels - 2; ++k) {
    const double w = double(kLevels - 1) / (kLevels - 1 - k);
    starts.push_back(std::bit_cast<uint32_t>(float(unitDistance * (w * w - 1.0))));
  }
  m_cellBase = int(starts.front() >> kCellShift);
  m_cellLast = int(starts.back() >> kCellShift) + 1 - m_cellBase;
  m_levelCells.assign(size_t(m_cellLast) + 1, LevelCell{});
  for (int c = 0; c <= m_cellLast; ++c) {
    LevelCell& cell = m_levelCells[size_t(c)];
    for (uint32_t start : starts) {
      const int at = int(start >> kCellShift) - m_cellBase;
      if (at < c) ++cell.below;
      if (at == c) cell.startBits = start;  // at most one: starts are >= 9% apart
    }
  }
  const auto& breaks = tf.breakpoints();
  m_sMin = breaks.front();
  m_sMax = breaks.back() > m_sMin ? breaks.back() : m_sMin + 1.0;
  m_step = (m_sMax - m_sMin) / (m_size - 1);
  m_invStep = 1.0 / m_step;
  const double below = m_sMin - 1.0, above = m_sMax + 1.0;  // outside the knots: constant
  m_colorBelow = tf.color(below), m_colorAbove = tf.color(above);
  m_sigmaBelow = tf.opacity(below) / unitDistance, m_sigmaAbove = tf.opacity(above) / unitDistance;

  const size_t n = size_t(m_size);
  m_meanSigma.assign(n * n, 0.0);
  m_ratio.assign(n * n * kLevels * 4, 0.0f);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n), [&](auto range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      for (size_t j = 0; j < n; ++j) {
        // Node scalars are clamped: rounding must not step outside the knot range.
        const double sf = std::min(scalarAt(int(i)), m_sMax);
        const double sb = std::min(scalarAt(int(j)), m_sMax);
        const double mean = m_exact.opticalDepth(Segment{0, 0.0, 1.0, sf, sb});
        m_meanSigma[i * n + j] = mean;
        for (int m = 0; m < kLevels; ++m) {
          const double length = levelLength(double(m) / (kLevels - 1), m_unit);
          const SegmentRadiance r = m_exact.integrate(Segment{0, 0.0, length, sf, sb});
          const double opacity = -std::expm1(-mean * length);
          float* out = &m_ratio[((i * n + j) * kLevels + m) * 4];
          for (int c = 0; c < 3; ++c) out[c] = opacity > 0.0 ? float(r.color[c] / opacity) : 0.0f;
        }
      }
    }
  });
}

SegmentRadiance PreintegratedIntegrator::lookupScalars(double sFront, double sBack,
                                                       double length) const {
  const auto coordinate = [&](double s) {
    return std::clamp((s - m_sMin) * m_invStep, 0.0, m_last);
  };
  return lookup(coordinate(sFront), coordinate(sBack), length);
}

SegmentRadiance PreintegratedIntegrator::integrateGeneral(const Segment& seg) const {
  const double length = seg.length();
  const double sEnter = seg.sEnter, sExit = seg.sExit;
  if (!(length > 0.0) || !std::isfinite(sEnter) || !std::isfinite(sExit)) return {};
  const bool inside = [&] {
    return sEnter >= m_sMin && sEnter <= m_sMax && sExit >= m_sMin && sExit <= m_sMax;
  }();
  if (inside) return lookupScalars(sEnter, sExit, length);
  // Cut the segment where the scalar leaves the knot range; outside it the transfer
  // function is constant and the piece is a homogeneous slab, c·(1 − e^{−σL}).
  double cuts[4] = {0.0, 1.0, 1.0, 1.0};
  int count = 1;
  if (sExit != sEnter) {
    for (double edge : {m_sMin, m_sMax}) {
      const double u = (edge - sEnter) / (sExit - sEnter);
      if (u > 0.0 && u < 1.0) cuts[count++] = u;
    }
  }
  if (count == 3 && cuts[2] < cuts[1]) std::swap(cuts[1], cuts[2]);
  cuts[count++] = 1.0;
  SegmentRadiance out;
  for (int k = 0; k + 1 < count; ++k) {
    const double u0 = cuts[k], u1 = cuts[k + 1];
    const double pieceLength = (u1 - u0) * length;
    if (!(pieceLength > 0.0)) continue;
    const double sa = sEnter + u0 * (sExit - sEnter), sb = sEnter + u1 * (sExit - sEnter);
    const double mid = 0.5 * (sa + sb);
    SegmentRadiance r;
    if (mid < m_sMin || mid > m_sMax) {
      const bool lo = mid < m_sMin;
      const double tau = (lo ? m_sigmaBelow : m_sigmaAbove) * pieceLength;
      r.transmittance = std::exp(-tau);
      r.color = -std::expm1(-tau) * (lo ? m_colorBelow : m_colorAbove);
    } else {
      r = lookupScalars(sa, sb, pieceLength);
    }
    out.color += out.transmittance * r.color;
    out.transmittance *= r.transmittance;
  }
  return out;
}

PreintegrationError PreintegratedIntegrator::errorBound(double maxLength) const {
  // Length cells up to the one holding maxLength.
  const int levelCells = std::clamp(
      int(std::ceil(lengthCoordinate(maxLength, m_unit) * (kLevels - 1))), 1, kLevels - 1);
  const size_t cells = size_t(m_size - 1);
  std::vector<PreintegrationError> perRow(cells);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, cells), [&](auto range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      PreintegrationError e;
      for (size_t j = 0; j < cells; ++j) {
        const double sf = scalarAt(int(i)) + 0.5 * m_step, sb = scalarAt(int(j)) + 0.5 * m_step;
        for (int m = 0; m < levelCells; ++m) {
          const double length = levelLength((m + 0.5) / (kLevels - 1), m_unit);
          const Segment seg{0, 0.0, length, sf, sb};
          const SegmentRadiance want = m_exact.integrate(seg), got = lookupScalars(sf, sb, length);
          for (int c = 0; c < 3; ++c)
            e.color = std::max(e.color, std::abs(got.color[c] - want.color[c]));
          e.transmittance =
              std::max(e.transmittance, std::abs(got.transmittance - want.transmittance));
        }
      }
      perRow[i] = e;
    }
  });
  PreintegrationError bound;
  for (const auto& e : perRow) {
    bound.color = std::max(bound.color, 2.0 * e.color);
    bound.transmittance = std::max(bound.transmittance, 2.0 * e.transmittance);
  }
  return bound;
}

}  // namespace tet
