// SPDX-License-Identifier: AGPL-3.0-or-later
// Face-neighbour build and mesh check on large alt5 grids. Run:
//   ./build/bench/neighbours_bench --benchmark_repetitions=5
// (the default scene's mesh is the 64³ alt5 grid; its check time is BM_CheckMesh/64).
#include <benchmark/benchmark.h>
#include <oneapi/tbb/global_control.h>
#include <sys/resource.h>

#include <map>
#include <memory>
#include <optional>

#include "mesh/grid.h"
#include "mesh/mesh_check.h"
#include "mesh/neighbours.h"

namespace {

// One grid per size, built once: the benchmark times only the structure under test.
const tet::TetMesh& gridMesh(uint32_t points) {
  static std::map<uint32_t, std::unique_ptr<tet::TetMesh>> cache;
  auto& slot = cache[points];
  if (!slot) {
    const tet::GridDims d{points, points, points};
    std::vector<double> scalars(d.pointCount());
    for (size_t i = 0; i < scalars.size(); ++i) scalars[i] = double(i % 251);
    slot = std::make_unique<tet::TetMesh>(
        tet::gridToTetMesh(d, tet::regularGridPoints(d, glm::dvec3(0), glm::dvec3(1)),
                           std::move(scalars), tet::GridSplit::kAlt5));
  }
  return *slot;
}

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

// Args: grid points per axis, worker threads (0: all cores).
void BM_FaceNeighbours(benchmark::State& state) {
  const tet::TetMesh& mesh = gridMesh(uint32_t(state.range(0)));
  std::optional<tbb::global_control> limit;
  if (state.range(1) > 0)
    limit.emplace(tbb::global_control::max_allowed_parallelism, size_t(state.range(1)));
  for (auto _ : state) {
    tet::FaceNeighbours nb(mesh);
    benchmark::DoNotOptimize(nb.codes().data());
  }
  state.counters["tets"] = double(mesh.tetCount());
  state.counters["tets_per_s"] =
      benchmark::Counter(double(mesh.tetCount()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["peak_rss_mb"] = peakRssMb();
}
// 128³ points: 127³ cells × 5 = 10,241,915 tets.
BENCHMARK(BM_FaceNeighbours)
    ->Args({64, 0})
    ->Args({64, 1})
    ->Args({128, 0})
    ->Args({128, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_CheckMesh(benchmark::State& state) {
  const tet::TetMesh& mesh = gridMesh(uint32_t(state.range(0)));
  for (auto _ : state) {
    const tet::MeshReport r = tet::checkMesh(mesh);
    if (!r.valid()) state.SkipWithError("alt5 grid reported invalid");
  }
  state.counters["tets"] = double(mesh.tetCount());
  state.counters["peak_rss_mb"] = peakRssMb();
}
BENCHMARK(BM_CheckMesh)->Arg(64)->Arg(128)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
