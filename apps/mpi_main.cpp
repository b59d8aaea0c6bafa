// SPDX-License-Identifier: AGPL-3.0-or-later
// tetrender-mpi: sort-last rendering over MPI. `mpirun -n N tetrender-mpi [render] [MESH]
// [options]` takes the options of `tetrender render`; every process reads its share of the
// mesh, the tets are redistributed into the convex regions of a k-d split (cut exactly at
// the planes), every process renders its region, and the partial images are composited in
// visibility order into one image that rank 0 writes.
#include <oneapi/tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>

#include "apps/progress.h"
#include "apps/scene.h"
#include "io/image_io.h"
#include "io/mesh_reader.h"
#include "io/pvtu.h"
#include "mesh/kd_partition.h"
#include "parallel/mpi_comm.h"
#include "render/image_composite.h"
#include "tetrender/default_scene.h"
#include "tetrender/legend.h"
#include "tetrender/prepared_scene.h"
#include "tetrender/run_stats.h"
#include "tetrender/scene_file.h"

namespace tet {
namespace {

// The centroid sample that balances the k-d split: about this many tets in all.
constexpr uint64_t kCentroidSample = 200000;

std::vector<cli::OptionSpec> mpiRenderOptionSpecs() {
  auto specs = sceneOptionSpecs();
  specs.push_back({"out", "FILE", "output image, written by rank 0", "tetrender.png"});
  specs.push_back(
      {"alpha", "", "write RGBA = (C, A) premultiplied instead of C over background", ""});
  specs.push_back({"stats", "FILE.json",
                   "timings and counts as JSON, with \"ranks\" and \"per_rank\" (read, "
                   "redistribute, render, composite seconds, bytes sent, peak RSS)",
                   ""});
  specs.push_back({"composite", "METHOD",
                   "reduce (MPI_Reduce, non-commutative over) | gather (to rank 0)", "reduce"});
  specs.push_back({"quiet", "", "print nothing but errors", ""});
  specs.push_back({"help", "", "show this help", ""});
  return specs;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Runs `work` unless an earlier phase failed, then agrees with every rank on errors: all
// ranks throw together with the first failing rank's message.
void phase(const std::function<void()>& work) {
  std::string error;
  try {
    work();
  } catch (const std::exception& e) {
    error = e.what();
    if (error.empty()) error = "unknown error";
  }
  mpi::agreeOnErrors(error);
}

int renderMpi(const mpi::Session& session, const std::vector<std::string>& words) {
  const int rank = session.rank(), ranks = session.size();
  const auto specs = mpiRenderOptionSpecs();
  std::optional<cli::Args> parsed;
  phase([&] { parsed.emplace(words, specs, 1); });
  const cli::Args& args = *parsed;
  if (args.has("help")) {
    if (rank == 0)
      std::cout << cli::helpText(
          "mpirun -n N tetrender-mpi [render] [MESH] [options]",
          "Sort-last parallel rendering (README \"Rendering over MPI\"). With a .pvtu every\n"
          "process reads only its share of the pieces; any other MESH is read by rank 0.\n"
          "The tets are redistributed into N convex regions of a k-d split balanced by tet\n"
          "count (tets straddling a plane cut exactly, the field unchanged), each process\n"
          "renders its region to a premultiplied RGBA image, and the images are composited\n"
          "front to back in the order of the regions seen from the eye; rank 0 writes the\n"
          "image. Options as `tetrender render`; --pixel is not available here.",
          specs);
    return 0;
  }
  const std::string out = args.get("out").value_or("tetrender.png");
  const bool quiet = args.has("quiet") || rank != 0;
  mpi::CompositeMethod method = mpi::CompositeMethod::kReduce;

  // Read: this rank's share of the mesh.
  const auto readStart = std::chrono::steady_clock::now();
  TetMesh local;
  bool isDefault = true;
  std::string label = kDefaultSceneLabel;
  SceneSpec spec;
  phase([&] {
    if (auto c = args.get("composite")) {
      if (*c == "gather")
        method = mpi::CompositeMethod::kGather;
      else if (*c != "reduce")
        throw std::runtime_error("--composite: '" + *c + "' is not reduce or gather");
    }
    // Every option checked before any work (the real extent comes after reading).
    spec = sceneSpec(args);  // the --scene file, then the flags over it
    refuseAnimation(spec);
    isDefault = spec.mesh.empty();
    if (!isDefault) label = spec.mesh;
    if (rank == 0) checkImageWritable(out);  // fail before any work, write nothing
    const MeshReadOptions& read = spec.read;
    if (!isDefault && std::filesystem::path(label).extension() == ".pvtu") {
      const auto pieces = readPvtuIndex(label);
      const size_t first = pieces.size() * size_t(rank) / size_t(ranks),
                   last = pieces.size() * size_t(rank + 1) / size_t(ranks);
      local = readVtuPieces({pieces.begin() + first, pieces.begin() + last}, read.field);
    } else if (rank == 0) {
      local = isDefault ? defaultSceneMesh() : readMesh(label, read);
      if (local.cellData())
        throw std::runtime_error(label + ": '" + local.scalarName() +
                                 "' is cell data, which the MPI renderer does not distribute; "
                                 "add --cell-to-point");
    }
  });
  const double readSeconds = secondsSince(readStart);

  // Redistribute: a k-d split balanced by a sample of centroids, cut, exchange, weld.
  const auto redistStart = std::chrono::steady_clock::now();
  const mpi::GlobalExtent extent = mpi::globalExtent(local);
  const size_t stride = size_t(std::max<uint64_t>(1, extent.tets / kCentroidSample));
  const KdPartition kd(extent.bounds, mpi::allGather(sampleCentroids(local, stride)), ranks);
  uint64_t bytesExchanged = 0;
  Scene scene;
  if (ranks == 1) {
    scene.mesh = std::move(local);  // one region: the whole mesh, nothing to cut or send
  } else {
    std::vector<TetMesh> outgoing = kd.cut(local);
    local = TetMesh();
    phase([&] { scene.mesh = mpi::exchange(outgoing, bytesExchanged); });
  }
  const double redistributeSeconds = secondsSince(redistStart);

  phase([&] {
    TetMesh region = std::move(scene.mesh);
    scene = withFlagNames([&] {
      return resolveSceneForExtent(extent.bounds, extent.scalarMin, extent.scalarMax, label, spec,
                                   isDefault);
    });
    scene.mesh = std::move(region);
  });
  scene.meshLabel = label;
  // The cores of this machine, shared by the ranks on it.
  const int cores = tbb::info::default_concurrency();
  const int threads =
      scene.threads > 0 ? scene.threads : std::max(1, cores / std::max(1, session.localSize()));
  const ThreadLimit limit(threads);

  // Render this region with a transparent background.
  const auto prepareStart = std::chrono::steady_clock::now();
  const Camera camera(scene.camera);
  Image partial;
  TraceStats trace;
  double prepareSeconds = 0.0;
  uint64_t tetsKept = 0;
  phase([&] {
    if (scene.mesh.tetCount() == 0) {
      partial = Image(camera.width(), camera.height());
      return;
    }
    scene.meshLabel = "the region of " + label;  // what a refusal for memory names
    const PreparedScene prepared = prepare(scene, scene.mesh);
    prepareSeconds = secondsSince(prepareStart);
    tetsKept = prepared.source->stats().tetsKept;
    ProgressBar bar("tracing", !quiet);
    scene.render.progress = [&bar](size_t done, size_t total) { bar.update(done, total); };
    partial = render(camera, *prepared.source, prepared.integrator(), scene.render, &trace);
    scene.render.progress = nullptr;
    bar.finish();
  });

  // Composite front to back in the order of the regions seen from the eye (region r is
  // rank r).
  mpi::barrier();  // composite_s is the compositing alone, not waiting for the slowest
  const auto compositeStart = std::chrono::steady_clock::now();
  const std::vector<int> order = camera.orthographic() ? kd.visibilityOrderAlong(camera.forward())
                                                       : kd.visibilityOrder(camera.eye());
  uint64_t bytesComposited = 0;
  Image image = mpi::composite(partial, order, method, bytesComposited);
  partial = Image();
  const double compositeSeconds = secondsSince(compositeStart);

  phase([&] {
    if (rank == 0 && scene.legend) {
      const std::string field = spec.read.field.empty() ? scene.mesh.scalarName() : spec.read.field;
      drawLegend(image, scene.tf, field, scene.background);
    }
    if (rank == 0)
      writeImage(out, image, scene.background, args.has("alpha"), sceneImageTexts(spec, scene));
  });

  const nlohmann::json mine = {
      {"rank", rank},
      {"tets", scene.mesh.tetCount()},
      {"vertices", scene.mesh.vertexCount()},
      {"tets_kept", tetsKept},
      {"threads", threads},
      {"read_s", readSeconds},
      {"redistribute_s", redistributeSeconds},
      {"prepare_s", prepareSeconds},
      {"render_s", trace.traceSeconds},
      {"composite_s", compositeSeconds},
      {"bytes_sent_redistribute", bytesExchanged},
      {"bytes_sent_composite", bytesComposited},
      {"segments", trace.segments},
      {"peak_rss_mb", peakRssMb()},
  };
  const std::vector<std::string> all = mpi::gatherText(mine.dump());
  if (rank != 0) return 0;
  nlohmann::json perRank = nlohmann::json::array();
  uint64_t regionTets = 0;
  for (const std::string& text : all) {
    perRank.push_back(nlohmann::json::parse(text));
    regionTets += perRank.back()["tets"].get<uint64_t>();
  }
  if (auto statsPath = args.get("stats")) {
    nlohmann::json j = {
        {"mesh", label},
        {"vertices", extent.vertices},
        {"tets", extent.tets},
        {"tets_after_cuts", regionTets},
        {"width", camera.width()},
        {"height", camera.height()},
        {"backend", backendName(scene.backend)},
        {"integrator", integratorName(scene.integrator.kind)},
        {"samples", scene.integrator.samples},
        {"composite", method == mpi::CompositeMethod::kReduce ? "reduce" : "gather"},
        {"unit_distance", scene.integrator.unitDistance},
        {"ranks", ranks},
        {"per_rank", perRank},
    };
    writeJsonFile(*statsPath, j);
  }
  if (!quiet) {
    std::printf(
        "wrote %s (%dx%d): %s, %llu tets (%llu after cuts) on %d ranks, read %.3f s, "
        "redistribute %.3f s, render %.3f s, composite %.3f s (rank 0)\n",
        std::filesystem::absolute(out).lexically_normal().c_str(), camera.width(), camera.height(),
        label.c_str(), (unsigned long long)extent.tets, (unsigned long long)regionTets, ranks,
        readSeconds, redistributeSeconds, trace.traceSeconds, compositeSeconds);
  }
  return 0;
}

}  // namespace
}  // namespace tet

int main(int argc, char** argv) {
  tet::mpi::Session session(argc, argv);
  std::vector<std::string> words(argv + 1, argv + argc);
  if (!words.empty() && words[0] == "render") words.erase(words.begin());
  try {
    return tet::renderMpi(session, words);
  } catch (const std::exception& e) {
    // Every rank arrives here together (mpi::agreeOnErrors); one of them says why.
    if (session.rank() == 0) std::cerr << "tetrender-mpi: " << e.what() << "\n";
    return 1;
  }
}
