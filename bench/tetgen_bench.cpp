// SPDX-License-Identifier: AGPL-3.0-or-later
// TetGen on the sample surfaces: wall time of tetrahedralizeSurface() (the -d check, the
// meshing and the worker process included) and the distance-to-boundary field, with
// vertex and tet counts as counters. Run: ./build/bench/tetgen_bench
#include <benchmark/benchmark.h>

#include <string>

#include "io/surface_files.h"
#include "mesh/fields.h"
#include "mesh/tetgen_mesher.h"
#include "tests/test_paths.h"

namespace {

const std::string kMeshes = TET_MESHES_DIR + "/";

void meshSurface(benchmark::State& state, const std::string& name, double maxVolumeOfBox) {
  const tet::Surface surface = tet::readSurface(kMeshes + name);
  tet::TetGenOptions options;
  options.maxVolumeOfBox = maxVolumeOfBox;
  size_t tets = 0, vertices = 0;
  for (auto _ : state) {
    const tet::TetGenResult r = tet::tetrahedralizeSurface(surface, options, name);
    tets = r.mesh.tetCount();
    vertices = r.mesh.vertexCount();
    benchmark::DoNotOptimize(tets);
  }
  state.counters["tets"] = double(tets);
  state.counters["vertices"] = double(vertices);
}

void boundaryDistance(benchmark::State& state, const std::string& name) {
  tet::TetGenOptions options;
  options.maxVolumeOfBox = 1e-5;
  const tet::TetMesh mesh =
      tet::tetrahedralizeSurface(tet::readSurface(kMeshes + name), options, name).mesh;
  for (auto _ : state) {
    auto d = tet::analyticField(mesh, tet::AnalyticField::kBoundaryDistance);
    benchmark::DoNotOptimize(d.data());
  }
  state.counters["vertices"] = double(mesh.vertexCount());
}

BENCHMARK_CAPTURE(meshSurface, sphere_q2, std::string("sphere.off"), 0.0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(meshSurface, bunny_q2, std::string("stanfordbunny.smesh"), 0.0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(meshSurface, bunny_render_default, std::string("stanfordbunny.smesh"), 1e-5)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(meshSurface, fandisk_q2, std::string("fandisk.off"), 0.0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(meshSurface, example_poly_q2, std::string("example.poly"), 0.0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(boundaryDistance, bunny, std::string("stanfordbunny.smesh"))
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
