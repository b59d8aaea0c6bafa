// SPDX-License-Identifier: AGPL-3.0-or-later
// Shared helpers for the tests: independent reference computations, not code under test.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "mesh/bounds.h"
#include "render/ray.h"

namespace tet::testing {

/// The chord of an axis-aligned box along a ray with t >= 0 (slab method): the exact
/// length a watertight renderer must account for.
inline double boxChord(const Ray& ray, const Bounds& box) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (ray.dir[a] == 0.0) {
      if (ray.origin[a] < box.lo[a] || ray.origin[a] > box.hi[a]) return 0.0;
      continue;
    }
    double ta = (box.lo[a] - ray.origin[a]) / ray.dir[a];
    double tb = (box.hi[a] - ray.origin[a]) / ray.dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0 ? t1 - t0 : 0.0;
}

}  // namespace tet::testing
