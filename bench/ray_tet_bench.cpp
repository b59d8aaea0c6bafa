// SPDX-License-Identifier: AGPL-3.0-or-later
// What watertightness costs: intersectTet (canonical face planes sorted by global vertex
// index, simulation of simplicity for rays in a face plane) against the same clipping with
// the tet's own face order and no perturbation (a local copy, below), on the rays of one
// image of a kuhn6 grid.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "mesh/grid.h"
#include "render/camera.h"
#include "render/ray_tet.h"

namespace tet {
namespace {

// Plane clipping in the tet's own face order: not watertight (two tets sharing a face may
// compute different planes) and no decision for rays in a face plane.
std::optional<TetCrossing> intersectTetNaive(const Ray& ray, const std::array<glm::dvec3, 4>& p) {
  double tEnter = 0.0, tExit = std::numeric_limits<double>::infinity();
  std::array<double, 4> lambda0{}, lambdaRate{};
  for (int i = 0; i < 4; ++i) {
    const glm::dvec3& a = p[(i + 1) % 4];
    const glm::dvec3 n = glm::cross(p[(i + 2) % 4] - a, p[(i + 3) % 4] - a);
    const double height = glm::dot(n, p[i] - a);
    if (!(height != 0.0)) return std::nullopt;
    const double dist = glm::dot(n, ray.origin - a), rate = glm::dot(n, ray.dir);
    lambda0[i] = dist / height;
    lambdaRate[i] = rate / height;
    const double inRate = height > 0.0 ? rate : -rate;
    if (inRate == 0.0) {
      if (!((height > 0.0 ? dist : -dist) > 0.0)) return std::nullopt;
      continue;
    }
    const double t = -dist / rate;
    if (inRate > 0.0)
      tEnter = std::max(tEnter, t);
    else
      tExit = std::min(tExit, t);
  }
  if (!(tEnter < tExit) || !std::isfinite(tExit)) return std::nullopt;
  TetCrossing c;
  c.tEnter = tEnter;
  c.tExit = tExit;
  for (int i = 0; i < 4; ++i) {
    c.baryEnter[i] = std::clamp(lambda0[i] + tEnter * lambdaRate[i], 0.0, 1.0);
    c.baryExit[i] = std::clamp(lambda0[i] + tExit * lambdaRate[i], 0.0, 1.0);
  }
  return c;
}

struct Workload {
  TetMesh mesh;
  std::vector<Ray> rays;
};

// A 16³-cell kuhn6 grid and 64×64 rays of an oblique view; every ray against every tet of
// one row of cells it may cross is too many, so each ray is tested against 64 tets.
const Workload& workload() {
  static const Workload w = [] {
    const GridDims d{17, 17, 17};
    Workload w{gridToTetMesh(d, regularGridPoints(d, {0, 0, 0}, {1, 1, 1}),
                             std::vector<double>(d.pointCount(), 1.0), GridSplit::kKuhn6),
               {}};
    CameraSpec spec;
    spec.eye = {30, -20, 25};
    spec.target = {8, 8, 8};
    spec.up = {0, 0, 1};
    spec.width = spec.height = 64;
    const Camera camera(spec);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) w.rays.push_back(camera.pixelRay(x, y));
    return w;
  }();
  return w;
}

template <bool kCanonical>
void rayTet(benchmark::State& state) {
  const Workload& w = workload();
  const size_t tets = w.mesh.tetCount();
  size_t hits = 0, tests = 0;
  for (auto _ : state) {
    for (size_t r = 0; r < w.rays.size(); ++r) {
      for (size_t k = 0; k < 64; ++k) {
        const size_t t = (r * 7919 + k * 104729) % tets;
        const auto p = w.mesh.tetPoints(t);
        const auto c = kCanonical ? intersectTet(w.rays[r], p, w.mesh.tets()[t])
                                  : intersectTetNaive(w.rays[r], p);
        hits += c.has_value();
        benchmark::DoNotOptimize(c);
        ++tests;
      }
    }
  }
  state.SetItemsProcessed(int64_t(tests));
  state.counters["hit_fraction"] = double(hits) / double(std::max<size_t>(tests, 1));
}

BENCHMARK(rayTet<true>)->Name("intersectTet/canonical_planes_sos");
BENCHMARK(rayTet<false>)->Name("intersectTet/own_face_order_no_sos");

}  // namespace
}  // namespace tet

BENCHMARK_MAIN();
