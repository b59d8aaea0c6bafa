// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <glm/glm.hpp>

#include "render/segment.h"
#include "render/segment_radiance.h"

namespace tet {

/// The per-ray state an integrator carries from one segment to the next (its `Cursor`
/// type, e.g. ExactCursor: the transfer-function interval at the last exit), or an empty
/// struct for an integrator without one.
template <class Integ>
struct IntegratorCursor {
  struct type {};
};
template <class Integ>
requires requires { typename Integ::Cursor; }
struct IntegratorCursor<Integ> {
  using type = typename Integ::Cursor;
};

/// One segment's radiance by `integ`, from and into the ray's cursor where it has one.
template <class Integ>
SegmentRadiance integrateSegment(const Integ& integ, const Segment& seg,
                                 typename IntegratorCursor<Integ>::type& cursor) {
  if constexpr (requires { typename Integ::Cursor; })
    return integ.integrate(seg, cursor);
  else
    return integ.integrate(seg);
}

/// Front-to-back compositing of one ray (seed paper eq. 4–5 with the colour premultiplied):
/// C += T·c_seg, T *= T_seg, until T falls below the termination threshold. The consumer
/// end of the streaming seam: a source hands segments in front-to-back order to add() and
/// stops as soon as it returns false, so no segment past that point is ever computed.
/// `Integ` is one alternative of the Integrator variant; add() is inlined into the source's
/// loop (no virtual call per segment). It carries the integrator's per-ray cursor, so that
/// each segment starts where the last one left the transfer function.
template <class Integ>
class Compositor {
 public:
  Compositor(const Integ& integ, double termination)
      : m_integ(&integ), m_termination(termination) {}

  /// True while the ray still needs segments (T >= termination).
  bool wantsMore() const { return !(m_transmittance < m_termination); }
  /// Integrates and composites one segment; returns wantsMore() afterwards.
  bool add(const Segment& seg) {
    const SegmentRadiance r = integrateSegment(*m_integ, seg, m_cursor);
    m_color += m_transmittance * r.color;
    m_transmittance *= r.transmittance;
    ++m_integrated;
    return wantsMore();
  }
  /// C, premultiplied.
  const glm::dvec3& color() const { return m_color; }
  /// T after the segments added so far.
  double transmittance() const { return m_transmittance; }
  /// How many segments were integrated.
  uint64_t integrated() const { return m_integrated; }

  /// The per-ray state, for a caller that integrates and composites a packet of rays itself
  /// (the walk's packet kernel) and hands it back: the integrator's cursor, and restore().
  typename IntegratorCursor<Integ>::type& cursor() { return m_cursor; }
  void restore(const glm::dvec3& color, double transmittance, uint64_t integrated) {
    m_color = color;
    m_transmittance = transmittance;
    m_integrated = integrated;
  }

  /// Writes RGBA = (C, 1 − T) as the renderer stores it.
  void store(float* px) const {
    px[0] = float(m_color.r), px[1] = float(m_color.g), px[2] = float(m_color.b);
    px[3] = float(1.0 - m_transmittance);
  }

 private:
  const Integ* m_integ;
  [[no_unique_address]] typename IntegratorCursor<Integ>::type m_cursor{};
  double m_termination;
  glm::dvec3 m_color{0.0};
  double m_transmittance = 1.0;
  uint64_t m_integrated = 0;
};

}  // namespace tet
