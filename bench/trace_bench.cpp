// SPDX-License-Identifier: AGPL-3.0-or-later
// The walk's trace of one frame, repeated, timed by the process's CPU clock: what a kernel
// change is measured with on a machine shared with other work, where wall time drifts with
// the load (a preempted thread's wait is not CPU time; the fastest of K passes drops most
// of the rest). The frame is the perf suite's wave view (bench/perf_suite.py: WAVE_VIEW,
// 512², unit distance 1, the default early termination, `exact` unless told).
//   trace_bench MESH.vtk TF.json [PASSES] [THREADS] [INTEGRATOR]
// Traces with the scalar walk (--simd sse2) and with each packet kernel the CPU runs (AVX2,
// AVX-512) in turn, and prints one line per pass, the fastest of each, in ns per crossing
// per core, and its ratio to the scalar walk's.
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <exception>
#include <stdexcept>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "render/renderer.h"
#include "render/walk_mesh.h"
#include "bench/wave_view.h"
#include "tetrender/scene.h"

namespace {
double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 6) {
    std::fprintf(stderr, "usage: trace_bench MESH TF.json [PASSES] [THREADS] [INTEGRATOR]\n");
    return 2;
  }
  try {
    const int passes = argc > 3 ? std::stoi(argv[3]) : 5;
    const int threads = argc > 4 ? std::stoi(argv[4]) : 1;
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    tet::SceneSpec spec = tet::bench::waveView(argv[1], argv[2]);
    if (argc > 5) {
      const auto kind = tet::parseIntegratorKind(argv[5]);
      if (!kind) throw std::invalid_argument(std::string("unknown integrator '") + argv[5] + "'");
      spec.integrator = *kind;
      spec.samples = 1;
    }
    const tet::Scene scene = tet::loadScene(spec);
    const tet::Camera camera(scene.camera);
    const tet::Integrator integrator = tet::makeIntegrator(scene.integrator, scene.tf);
    tet::RenderSettings settings;
    settings.termination = scene.render.termination;
    // Every kernel this CPU runs, their passes interleaved (the load of other work hits
    // them alike).
    tet::SourceOptions options = scene.source;
    options.walkMesh = std::make_shared<const tet::WalkMesh>(scene.mesh);
    std::vector<std::pair<const char*, std::unique_ptr<tet::SegmentSource>>> kernels;
    const std::pair<tet::SimdChoice, const char*> choices[] = {
        {tet::SimdChoice::kSse2, "scalar (sse2)"},
        {tet::SimdChoice::kAvx2, "packets (avx2)"},
        {tet::SimdChoice::kAvx512, "packets (avx512)"}};
    for (const auto& [choice, name] : choices) {
      options.simd = choice;
      try {
        kernels.emplace_back(name, tet::makeSegmentSource(tet::BackendKind::kWalk, scene.mesh,
                                                          camera, scene.tf, options));
      } catch (const std::invalid_argument& e) {
        std::printf("%-26s not measured: %s\n", name, e.what());
      }
    }
    std::vector<double> best(kernels.size(), 1e300);
    for (int pass = 0; pass < passes; ++pass) {
      for (size_t k = 0; k < kernels.size(); ++k) {
        tet::TraceStats stats;
        const double start = cpuSeconds();
        tet::render(camera, *kernels[k].second, integrator, settings, &stats);
        const double ns = 1e9 * (cpuSeconds() - start) / double(stats.segments);
        best[k] = std::min(best[k], ns);
        std::printf("pass %d %-26s %.2f ns per crossing per core (%llu crossings)\n", pass,
                    kernels[k].first, ns, static_cast<unsigned long long>(stats.segments));
      }
    }
    for (size_t k = 0; k < kernels.size(); ++k)
      std::printf("fastest %-26s %.2f ns per crossing per core, %.3f of scalar\n",
                  kernels[k].first, best[k], best[k] / best[0]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trace_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
