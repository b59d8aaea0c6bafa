// SPDX-License-Identifier: AGPL-3.0-or-later
// The walk's prepare by lifetime, and what a transfer-function edit in the viewer costs:
//   prepare_bench [MESH [TF.json]] [--runs K] [--threads N]
// With no MESH, the embedded default scene (its own transfer function and camera); else MESH
// with TF.json (bench/wave_tf.json for the perf suite's wave meshes) or the default ramp,
// and the default camera. Prints the medians of K runs (default 5) of
//  - mesh: the per-mesh part (PreparedMesh, the walk's face pairing and shape pass);
//  - edit: a transfer-function edit, from the new transfer function to the first view's
//    source ready to trace — what the viewer's prepareRequest() builds on an edit (the look:
//    the integrator's tables, the walk's visibility flags and entry structure; the view);
//  - view: a camera move under the same look;
//  - total: mesh + edit, the first frame's prepare.
// The edit alternates between the scene's transfer function and one with every opacity knot
// moved up by 2% of the scalar range (the visible region changes each time), runs
// interleaved with the mesh part so that the machine's load falls on both alike.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "tetrender/prepared_scene.h"
#include "tetrender/scene.h"

namespace {

// Wall and CPU (every thread of the process) seconds since construction.
struct Timer {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  double cpu = cpuSeconds();
  static double cpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  }
  std::pair<double, double> seconds() const {
    return {std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count(),
            cpuSeconds() - cpu};
  }
};

struct Times {
  std::vector<double> wall, cpu;
  void add(std::pair<double, double> t) { wall.push_back(t.first), cpu.push_back(t.second); }
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The scene's transfer function with every opacity knot moved up by `shift`.
tet::TransferFunction shifted(const tet::TransferFunction& tf, double shift) {
  std::vector<tet::OpacityKnot> opacity = tf.opacityKnots();
  for (auto& k : opacity) k.s += shift;
  return tet::TransferFunction(tf.colorKnots(), std::move(opacity));
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> positional;
  int runs = 5, threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::max(1, std::stoi(argv[++i]));
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::stoi(argv[++i]);
    } else if (!a.empty() && a[0] != '-' && positional.size() < 2) {
      positional.push_back(a);
    } else {
      std::fprintf(stderr, "usage: prepare_bench [MESH [TF.json]] [--runs K] [--threads N]\n");
      return 2;
    }
  }
  try {
    tet::SceneSpec spec;
    if (!positional.empty()) {
      spec.mesh = positional[0];
      if (positional.size() > 1) spec.tfPath = positional[1];
    }
    const tet::ThreadLimit limit(threads);
    const tet::Scene scene = tet::loadScene(spec);
    const tet::TransferFunction& tfA = scene.tf;
    const auto& knots = scene.mesh.scalars();
    const auto [lo, hi] = std::minmax_element(knots.begin(), knots.end());
    const tet::TransferFunction tfB = shifted(tfA, 0.02 * (*hi - *lo));
    Times meshTimes, editTimes, viewTimes, totalTimes;
    uint64_t keptA = 0, keptB = 0;
    for (int r = 0; r < runs; ++r) {
      Timer timer;
      auto meshPart =
          std::make_shared<const tet::PreparedMesh>(scene.mesh, scene.meshLabel, scene.source);
      meshPart->sourceOptions(tet::BackendKind::kWalk);
      const auto meshSeconds = timer.seconds();
      meshTimes.add(meshSeconds);
      // The first look (as the viewer's first frame), then the edit.
      timer = Timer();
      const tet::PreparedScene first =
          tet::prepare(meshPart, tet::BackendKind::kWalk, tfA, scene.integrator, scene.camera);
      const auto firstSeconds = timer.seconds();
      totalTimes.add({meshSeconds.first + firstSeconds.first, meshSeconds.second + firstSeconds.second});
      keptA = first.source->stats().tetsKept;
      timer = Timer();
      const tet::PreparedScene edited =
          tet::prepare(meshPart, tet::BackendKind::kWalk, tfB, scene.integrator, scene.camera);
      editTimes.add(timer.seconds());
      keptB = edited.source->stats().tetsKept;
      timer = Timer();
      const tet::PreparedScene moved = tet::prepareView(edited.look, scene.camera);
      viewTimes.add(timer.seconds());
    }
    std::printf("%s: %zu tets, %zu vertices, %d threads, %d runs (medians; wall s, CPU s of all threads)\n",
                scene.meshLabel.c_str(), scene.mesh.tetCount(), scene.mesh.vertexCount(),
                limit.threads(), runs);
    const auto row = [](const char* name, const Times& t, const std::string& what) {
      std::printf("%-5s %8.4f s  cpu %8.4f s  (%s)\n", name, median(t.wall), median(t.cpu),
                  what.c_str());
    };
    row("mesh", meshTimes, "face pairing, shape pass");
    row("edit", editTimes,
        "transfer-function edit to tracing start; " + std::to_string(keptA) + " / " +
            std::to_string(keptB) + " tets kept");
    row("view", viewTimes, "camera move");
    row("total", totalTimes, "first frame's prepare");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "prepare_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
