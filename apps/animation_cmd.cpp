// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender render --orbit N` and `tetrender render SERIES.pvd`: the frames of an
// animation, written as image files or piped to ffmpeg.
#include "apps/animation_cmd.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numeric>
#include <optional>

#include "apps/progress.h"
#include "apps/scene.h"
#include "io/frame_output.h"
#include "io/image_io.h"
#include "io/pvd.h"
#include "tetrender/animation.h"
#include "tetrender/reports.h"
#include "tetrender/run_stats.h"
#include "tetrender/scene_file.h"

namespace tet {
namespace {

// The scene without its mesh (moved into `mesh`): cheap to copy, as each frame's image
// keeps it with that frame's camera.
Scene withoutMesh(Scene& scene, TetMesh& mesh) {
  mesh = std::move(scene.mesh);
  scene.mesh = TetMesh();  // a moved-from mesh is valid but unspecified: make it empty
  return scene;
}

std::string secondsList(const std::vector<double>& v) {
  if (v.empty()) return "0";
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  char text[128];
  std::snprintf(text, sizeof text, "%.3g s a frame (min %.3g, max %.3g)", mean, *lo, *hi);
  return text;
}

}  // namespace

bool isAnimation(const SceneSpec& spec) { return spec.orbit > 0 || isTimeSeriesPath(spec.mesh); }

int renderAnimation(const cli::Args& args, const SceneSpec& specGiven) {
  const bool series = isTimeSeriesPath(specGiven.mesh);
  if (series && specGiven.orbit > 0)
    throw std::runtime_error("--orbit: " + specGiven.mesh +
                             " is a time series, whose frames are its steps");
  if (args.has("pixel"))
    throw std::runtime_error("--pixel traces one pixel of one view, not of an animation");
  const std::string out = args.get("out").value_or("tetrender_%04d.png");
  const bool quiet = args.has("quiet"), alpha = args.has("alpha");

  // Every check that needs no mesh, before any work: the frames, the output.
  std::vector<PvdStep> steps;
  if (series) steps = readPvd(specGiven.mesh);
  const int frames = series ? int(steps.size()) : specGiven.orbit;
  const bool movie = isMoviePath(out);
  if (movie) {
    if (alpha) throw std::runtime_error("--alpha: " + out + ": a movie has no alpha channel");
    if (!ffmpegAvailable())
      throw std::runtime_error(out +
                               ": a movie needs the ffmpeg program, which is not "
                               "installed (Debian: apt install ffmpeg); or write frames "
                               "with --out DIR/f_%04d.png");
    const auto dir = std::filesystem::path(out).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
      throw std::runtime_error(out + ": folder '" + dir.string() + "' does not exist");
  } else {
    checkFramePattern(out, frames);
    const std::string first = frameFileName(out, 0);
    const auto dir = std::filesystem::path(first).parent_path();
    std::error_code ec;
    if (!dir.empty()) std::filesystem::create_directories(dir, ec);
    checkImageWritable(first);
  }

  // What the process holds before the mesh (its heap; code and libraries are counted after
  // the frames), for the memory account of --stats.
  ProcessMemory process;
  process.atStart = anonymousResidentBytes();

  // Load: an orbit reads its mesh once; a time series every step (and keeps what fits).
  SceneSpec spec = specGiven;
  Scene scene;
  TetMesh mesh;
  std::optional<TimeSeries> timeSeries;
  if (series) {
    timeSeries = withFlagNames([&] { return loadTimeSeries(spec); });
    scene = timeSeries->scene;
    if (const auto savePath = args.get("save-scene")) writeSceneFile(*savePath, spec, scene);
  } else {
    Scene loaded = loadScene(args, &spec, true);
    scene = withoutMesh(loaded, mesh);
  }

  std::unique_ptr<MovieWriter> writer;
  if (movie)
    writer = std::make_unique<MovieWriter>(out, scene.camera.width, scene.camera.height, spec.fps);

  // Each frame's image keeps the scene of that frame alone: its camera, its step's mesh.
  SceneSpec frameSpec = spec;
  frameSpec.orbit = 0;
  Scene frameScene = scene;
  RenderResult last;
  std::vector<uint64_t> stepTets;
  std::string firstName, lastName;
  const auto sink = [&](const AnimationFrame& frame) {
    last.image = frame.image;
    last.trace = frame.trace;
    last.source = frame.source;
    last.backend = frame.backend;
    stepTets.push_back(frame.mesh->tetCount());
    if (writer) {
      writer->addFrame(frame.image, scene.background);
      return;
    }
    frameScene.camera = frame.camera;
    if (frame.step)
      frameSpec.mesh = frame.step->files.size() == 1 ? frame.step->files[0] : spec.mesh;
    const std::string name = frameFileName(out, frame.index);
    writeImage(name, frame.image, scene.background, alpha, sceneImageTexts(frameSpec, frameScene));
    if (frame.index == 0) firstName = name;
    lastName = name;
  };

  ProgressBar bar("rendering " + std::to_string(frames) + " frames", !quiet);
  const auto progress = [&bar](size_t done, size_t total) { bar.update(done, total); };
  const AnimationStats stats = series ? renderTimeSeries(*timeSeries, spec, sink, progress)
                                      : renderOrbit(scene, mesh, frames, sink, progress);
  bar.finish();
  if (writer) writer->finish();

  if (auto statsPath = args.get("stats")) {
    last.prepareSeconds = stats.prepareSeconds;
    last.threads = ThreadLimit(scene.threads).threads();
    process.codeAndLibraries = fileResidentBytes();
    nlohmann::json j = renderStatsJson(scene, last, process);
    const PrepareCounts counts = prepareCounts();
    j["frames"] = stats.frames;
    j["mesh_reads"] = meshReadCount();
    j["meshes_prepared"] = counts.meshes;
    j["walk_meshes_built"] = counts.walkMeshes;
    j["looks_prepared"] = counts.looks;
    j["views_prepared"] = counts.views;
    j["load_s"] = stats.loadSeconds;
    j["prepare_s"] = stats.prepareSeconds;
    j["trace_s"] =
        std::accumulate(stats.frameTraceSeconds.begin(), stats.frameTraceSeconds.end(), 0.0);
    j["frame_prepare_s"] = stats.framePrepareSeconds;
    j["frame_trace_s"] = stats.frameTraceSeconds;
    j["rays"] = stats.rays;
    j["segments"] = stats.segments;
    j.erase("rays_per_s");
    j.erase("segments_per_s");
    if (series) {
      nlohmann::json list = nlohmann::json::array();
      for (size_t k = 0; k < timeSeries->steps.size(); ++k)
        list.push_back({{"time", timeSeries->steps[k].time},
                        {"files", timeSeries->steps[k].files},
                        {"tets", k < stepTets.size() ? stepTets[k] : 0}});
      j["steps"] = list;
      j.erase("vertices");
      j.erase("tets");
    } else {
      j["vertices"] = mesh.vertexCount();
      j["tets"] = mesh.tetCount();
      for (const auto& [name, bytes] : mesh.memory()) {
        j["memory"][name] = bytes;
        j["memory_mb"] = j["memory_mb"].get<double>() + double(bytes) / (1024.0 * 1024.0);
      }
    }
    j["peak_rss_mb"] = peakRssMb();
    writeJsonFile(*statsPath, j);
  }
  if (!quiet) {
    const std::string where =
        writer
            ? std::filesystem::absolute(out).lexically_normal().string() + " (" +
                  std::to_string(stats.frames) + " frames at " + std::to_string(spec.fps) + " fps, "
            : std::to_string(stats.frames) + " frames " +
                  std::filesystem::absolute(firstName).lexically_normal().string() +
                  (stats.frames > 1 ? " … " + std::filesystem::path(lastName).filename().string()
                                    : std::string()) +
                  " (";
    std::string what;
    if (series)
      what = spec.mesh + ", " + std::to_string(timeSeries->steps.size()) + " steps";
    else
      what = scene.meshLabel + ", " + std::to_string(mesh.tetCount()) + " tets (" +
             std::to_string(last.source.tetsKept) + " kept)";
    const double prepare0 = stats.framePrepareSeconds.empty() ? 0.0 : stats.framePrepareSeconds[0];
    std::vector<double> views(stats.framePrepareSeconds.begin() + (series ? 0 : 1),
                              stats.framePrepareSeconds.end());
    std::printf("wrote %s%dx%d): %s, load %.3g s, ", where.c_str(), scene.camera.width,
                scene.camera.height, what.c_str(), stats.loadSeconds);
    if (series)
      std::printf("prepare %s, ", secondsList(stats.framePrepareSeconds).c_str());
    else
      std::printf("prepare %.3g s once, view %s, ", prepare0, secondsList(views).c_str());
    std::printf("trace %s\n", secondsList(stats.frameTraceSeconds).c_str());
  }
  return 0;
}

}  // namespace tet
