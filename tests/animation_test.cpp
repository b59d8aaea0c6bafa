// SPDX-License-Identifier: AGPL-3.0-or-later
// Animations (issue 22 part 4): an orbit's frames are the renders of its cameras, computed
// here from the rotation rule by another construction than the code's; the orbit builds its
// per-mesh and per-look parts once; a movie has its frames (ffprobe counts them); a .pvd
// time series gives one frame per step, each the render of that step's file alone with the
// transfer function over the union of the steps' ranges; bad patterns and bad .pvd files
// are one-line errors.
#include "tetrender/animation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <system_error>
#include <unistd.h>
#include <vector>

#include "io/image_io.h"
#include "io/pvtu.h"
#include "mesh/grid.h"
#include "test_paths.h"
#include "tetrender/render.h"

namespace fs = std::filesystem;

namespace tet {
namespace {

using nlohmann::json;

// A fresh directory of this process's own, removed when the process ends: ctest runs each
// test in a process of its own, two at a time, and a name shared between processes let one
// remove the other's mesh mid-run.
fs::path tempDir(const std::string& name) {
  struct Made {
    std::vector<fs::path> dirs;
    ~Made() {
      std::error_code ignored;
      for (const fs::path& d : dirs) fs::remove_all(d, ignored);
    }
  };
  static Made made;
  const fs::path dir = fs::temp_directory_path() /
                       ("tetrender_animation_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  made.dirs.push_back(dir);
  return dir;
}

// Runs tetrender with `args`; its stdout and stderr go to `log` (when given).
int run(const std::string& args, const fs::path& log = {}, const std::string& env = "") {
  std::string command = env + " " + std::string(TET_BINARY) + " " + args;
  if (!log.empty()) command += " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string readText(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string vec(const glm::dvec3& v) {
  char text[128];
  std::snprintf(text, sizeof text, "%.17g,%.17g,%.17g", v.x, v.y, v.z);
  return text;
}

// A small grid with a smooth field; `shift` moves the field's values (the steps of a series).
TetMesh gridMesh(double shift = 0.0) {
  const GridDims d{7, 6, 5};
  auto points = regularGridPoints(d, {0, 0, 0}, {1, 1, 1});
  std::vector<double> scalars(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    scalars[i] = 0.1 * points[i].x + 0.05 * points[i].z * points[i].y + shift;
  return gridToTetMesh(d, std::move(points), std::move(scalars), GridSplit::kAlt5);
}

// The camera of orbit frame k of n, built from the rule (docs: axis through the target along
// up, right-handed, 360°·k/n) in a frame of the axis: the arm split into its part along the
// axis and its part across it, the latter turned in the plane (e1, up × e1).
CameraSpec orbitFrame(const CameraSpec& first, int k, int n) {
  const glm::dvec3 u = glm::normalize(first.up);
  const glm::dvec3 arm = first.eye - first.target;
  const glm::dvec3 along = glm::dot(arm, u) * u;
  const glm::dvec3 across = arm - along;
  const double r = glm::length(across);
  const glm::dvec3 e1 = across / r, e2 = glm::cross(u, e1);
  const double theta = 2.0 * std::numbers::pi * k / n;
  CameraSpec c = first;
  c.eye = first.target + along + r * (std::cos(theta) * e1 + std::sin(theta) * e2);
  return c;
}

double maxDifference(const Image& a, const Image& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  if (a.rgba.size() != b.rgba.size()) return INFINITY;
  double worst = 0.0;
  for (size_t i = 0; i < a.rgba.size(); ++i)
    worst = std::max(worst, double(std::abs(a.rgba[i] - b.rgba[i])));
  return worst;
}

double sum(const Image& image) {
  double s = 0.0;
  for (const float v : image.rgba) s += v;
  return s;
}

SceneSpec orbitSpec(BackendKind backend) {
  SceneSpec spec;
  spec.width = 40;
  spec.height = 32;
  spec.backend = backend;
  spec.eye = glm::dvec3(3.0, 2.5, -9.0);
  spec.target = glm::dvec3(3.0, 2.5, 2.0);
  spec.up = glm::dvec3(0.3, 1.0, 0.2);  // not across the view: the orbit is a cone
  spec.termination = 0.0;
  return spec;
}

TEST(Orbit, TheCamerasTurnAboutUpThroughTheTarget) {
  const CameraSpec first = Camera(CameraSpec{}).spec();
  CameraSpec c = first;
  c.eye = {0, 0, 5};
  c.target = {0, 0, 0};
  c.up = {0, 1, 0};
  const auto cameras = orbitCameras(c, 4);
  ASSERT_EQ(cameras.size(), 4u);
  EXPECT_EQ(cameras[0].eye, c.eye) << "frame 0 is the camera given";
  // A quarter turn about +Y, right-handed: +Z goes to +X.
  EXPECT_NEAR(cameras[1].eye.x, 5.0, 1e-12);
  EXPECT_NEAR(cameras[1].eye.z, 0.0, 1e-12);
  EXPECT_NEAR(cameras[2].eye.z, -5.0, 1e-12);
  EXPECT_NEAR(cameras[3].eye.x, -5.0, 1e-12);
  for (const CameraSpec& k : cameras) {
    EXPECT_EQ(k.target, c.target);
    EXPECT_EQ(k.up, c.up);
  }
}

// N = 8 frames of one prepared scene against 8 renders, each prepared from nothing, of the
// cameras computed here.
TEST(Orbit, EightFramesEqualEightSeparateRendersOfTheSameCameras) {
  const TetMesh mesh = gridMesh();
  for (const BackendKind backend : {BackendKind::kWalk, BackendKind::kBvh}) {
    const Scene scene = resolveSceneFor(mesh, "grid", orbitSpec(backend));
    const PrepareCounts before = prepareCounts();
    std::vector<Image> frames;
    const AnimationStats stats = renderOrbit(scene, mesh, 8, [&](const AnimationFrame& f) {
      EXPECT_EQ(f.index, int(frames.size()));
      frames.push_back(f.image);
    });
    const PrepareCounts after = prepareCounts();
    ASSERT_EQ(frames.size(), 8u);
    EXPECT_EQ(stats.frames, 8);
    EXPECT_EQ(stats.frameTraceSeconds.size(), 8u);
    EXPECT_EQ(after.meshes - before.meshes, 1u) << "one per-mesh part";
    EXPECT_EQ(after.looks - before.looks, 1u) << "one per-look part";
    EXPECT_EQ(after.views - before.views, 8u) << "a view per frame";
    if (backend == BackendKind::kWalk) {
      EXPECT_EQ(after.walkMeshes - before.walkMeshes, 1u) << "the walk's face pairing once";
    }
    for (int k = 0; k < 8; ++k) {
      Scene single = scene;
      single.camera = orbitFrame(scene.camera, k, 8);
      const Image alone = renderScene(single, mesh).image;
      EXPECT_LE(maxDifference(frames[size_t(k)], alone), 1e-6)
          << backendName(backend) << " frame " << k;
      EXPECT_GT(sum(alone), 1.0) << "frame " << k << " shows the mesh";
    }
    EXPECT_GT(maxDifference(frames[0], frames[2]), 1e-3) << "the frames differ";
  }
}

const fs::path& meshDir() {
  static const fs::path dir = [] {
    const fs::path d = tempDir("meshes");
    writeVtu((d / "grid.vtu").string(), gridMesh());
    return d;
  }();
  return dir;
}

std::string orbitFlags() {
  const SceneSpec s = orbitSpec(BackendKind::kWalk);
  return " --size 40x32 --termination 0 --eye " + vec(*s.eye) + " --target " + vec(*s.target) +
         " --up " + vec(*s.up);
}

// Through the command line: the frames written, the counts in --stats, and a frame against
// the render of its camera alone.
TEST(OrbitCommand, WritesTheFramesAndCountsOneReadAndOnePrepare) {
  const fs::path dir = tempDir("cli");
  const std::string mesh = (meshDir() / "grid.vtu").string();
  ASSERT_EQ(run("render " + mesh + orbitFlags() + " --orbit 8 --out " +
                    (dir / "f/f_%03d.exr").string() + " --stats " + (dir / "stats.json").string(),
                dir / "log"),
            0)
      << readText(dir / "log");
  for (int k = 0; k < 8; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "f_%03d.exr", k);
    EXPECT_TRUE(fs::exists(dir / "f" / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir / "f" / "f_008.exr"));
  const json stats = json::parse(readText(dir / "stats.json"));
  EXPECT_EQ(stats["frames"], 8);
  EXPECT_EQ(stats["mesh_reads"], 1);
  EXPECT_EQ(stats["meshes_prepared"], 1);
  EXPECT_EQ(stats["looks_prepared"], 1);
  EXPECT_EQ(stats["views_prepared"], 8);
  EXPECT_EQ(stats["walk_meshes_built"], 1);
  EXPECT_EQ(stats["frame_trace_s"].size(), 8u);
  EXPECT_EQ(stats["frame_prepare_s"].size(), 8u);
  EXPECT_EQ(stats["rays"], 8 * 40 * 32);
  // The summary names the prepare once and the trace per frame.
  const std::string log = readText(dir / "log");
  EXPECT_NE(log.find("prepare"), std::string::npos) << log;
  EXPECT_NE(log.find("s a frame"), std::string::npos) << log;

  const SceneSpec s = orbitSpec(BackendKind::kWalk);
  CameraSpec first;
  first.eye = *s.eye;
  first.target = *s.target;
  first.up = *s.up;
  const CameraSpec third = orbitFrame(first, 3, 8);
  ASSERT_EQ(run("render " + mesh + " --size 40x32 --termination 0 --eye " + vec(third.eye) +
                " --target " + vec(third.target) + " --up " + vec(third.up) + " --out " +
                (dir / "alone.exr").string() + " --quiet"),
            0);
  EXPECT_LE(maxDifference(readImage((dir / "f/f_003.exr").string()),
                          readImage((dir / "alone.exr").string())),
            1e-6);
  // A frame keeps the scene of that frame alone (its camera, no orbit): rendered again it
  // is the same image, bit for bit.
  ASSERT_EQ(run("render --quiet --scene " + (dir / "f/f_003.exr").string() + " --out " +
                (dir / "again.exr").string()),
            0);
  EXPECT_EQ(readImage((dir / "f/f_003.exr").string()).rgba,
            readImage((dir / "again.exr").string()).rgba);
}

TEST(OrbitCommand, APatternWithoutAFrameNumberIsAnErrorNamingIt) {
  const fs::path dir = tempDir("pattern");
  const std::string mesh = (meshDir() / "grid.vtu").string();
  const std::string out = (dir / "still.png").string();
  ASSERT_NE(run("render " + mesh + " --orbit 3 --out " + out, dir / "log"), 0);
  const std::string log = readText(dir / "log");
  EXPECT_NE(log.find(out), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_FALSE(fs::exists(out));
  ASSERT_NE(run("render " + mesh + " --orbit 3 --out " + (dir / "f_%s.png").string(), dir / "log"),
            0);
  EXPECT_NE(readText(dir / "log").find("'%s' is not a frame number"), std::string::npos);
  ASSERT_NE(run("render " + mesh + " --orbit 0 --out " + (dir / "f_%d.png").string(), dir / "log"),
            0);
  EXPECT_NE(readText(dir / "log").find("--orbit"), std::string::npos) << readText(dir / "log");
}

int ffprobeFrames(const fs::path& movie, const fs::path& dir) {
  const std::string command =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=nb_read_frames -of csv=p=0 " +
      movie.string() + " > " + (dir / "probe").string() + " 2>&1";
  if (std::system(command.c_str()) != 0) return -1;
  return std::atoi(readText(dir / "probe").c_str());
}

TEST(OrbitCommand, AMovieHasItsFrames) {
  const fs::path dir = tempDir("movie");
  const std::string mesh = (meshDir() / "grid.vtu").string();
  for (const char* name : {"orbit.mp4", "orbit.webm"}) {
    ASSERT_EQ(run("render " + mesh + orbitFlags() + " --orbit 6 --size 41x31 --out " +
                      (dir / name).string(),
                  dir / "log"),
              0)
        << readText(dir / "log");
    EXPECT_EQ(ffprobeFrames(dir / name, dir), 6) << name;
  }
  // Nothing but the movies, the log and the probe's output is left in the folder.
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().rfind(".tmp", 0), std::string::npos) << entry.path();
}

// A fake ffmpeg that writes part of a movie and fails, and a PATH without ffmpeg: one line
// each, a non-zero exit, no movie left.
TEST(OrbitCommand, FfmpegFailingOrMissingLeavesNoMovie) {
  const fs::path dir = tempDir("ffmpeg_fails");
  const std::string mesh = (meshDir() / "grid.vtu").string();
  fs::create_directories(dir / "bin");
  {
    std::ofstream fake(dir / "bin" / "ffmpeg");
    fake << "#!/bin/sh\nfor last; do :; done\necho partial > \"$last\"\ncat > /dev/null\n"
            "echo 'Error: the encoder broke' >&2\nexit 1\n";
  }
  fs::permissions(dir / "bin" / "ffmpeg", fs::perms::owner_all);
  const fs::path movie = dir / "m.mp4";
  ASSERT_NE(run("render " + mesh + orbitFlags() + " --orbit 3 --out " + movie.string(), dir / "log",
                "PATH=" + (dir / "bin").string() + ":/usr/bin:/bin"),
            0);
  std::string log = readText(dir / "log");
  EXPECT_NE(log.find("the encoder broke"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_FALSE(fs::exists(movie));
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().rfind(".tmp", 0), std::string::npos) << entry.path();

  ASSERT_NE(run("render " + mesh + orbitFlags() + " --orbit 3 --out " + movie.string(), dir / "log",
                "PATH=" + (dir / "nothing").string()),
            0);
  log = readText(dir / "log");
  EXPECT_NE(log.find("ffmpeg"), std::string::npos) << log;
  EXPECT_NE(log.find("not installed"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_FALSE(fs::exists(movie));
}

// Three steps whose fields cover different ranges; each frame against the render of its
// step's file alone with the ramp over the union of the ranges, written here by hand in
// ParaView's preset format (the default ramp's knots: Cool to Warm, opacity 0 → 1).
TEST(TimeSeries, EachStepIsItsFileRenderedAloneWithTheRangeOfAllSteps) {
  const fs::path dir = tempDir("pvd");
  const double shifts[3] = {0.0, 0.4, 1.1};
  double lo = INFINITY, hi = -INFINITY;
  for (int k = 0; k < 3; ++k) {
    const TetMesh mesh = gridMesh(shifts[k]);
    for (const double s : mesh.scalars()) {
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    writeVtu((dir / ("step_" + std::to_string(k) + ".vtu")).string(), mesh);
  }
  {
    // Listed out of time order: ParaView plays them by time.
    std::ofstream pvd(dir / "series.pvd");
    pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n"
           "  <Collection>\n"
           "    <DataSet timestep=\"0.5\" part=\"0\" file=\"step_1.vtu\"/>\n"
           "    <DataSet timestep=\"0\" part=\"0\" file=\"step_0.vtu\"/>\n"
           "    <DataSet timestep=\"2\" part=\"0\" file=\"step_2.vtu\"/>\n"
           "  </Collection>\n</VTKFile>\n";
  }
  {
    const double mid = 0.5 * (lo + hi);
    char text[1024];
    std::snprintf(text, sizeof text,
                  "{\"Name\": \"ramp\", \"RGBPoints\": [%.17g, 0.231373, 0.298039, 0.752941, "
                  "%.17g, 0.865003, 0.865003, 0.865003, %.17g, 0.705882, 0.0156863, 0.14902], "
                  "\"Points\": [%.17g, 0, 0.5, 0, %.17g, 1, 0.5, 0]}",
                  lo, mid, hi, lo, hi);
    std::ofstream(dir / "ramp.json") << text;
  }
  const std::string common = orbitFlags() + " --unit-distance 0.2";
  ASSERT_EQ(run("render " + (dir / "series.pvd").string() + common + " --out " +
                    (dir / "frame_%d.exr").string() + " --stats " + (dir / "stats.json").string(),
                dir / "log"),
            0)
      << readText(dir / "log");
  EXPECT_FALSE(fs::exists(dir / "frame_3.exr"));
  const json stats = json::parse(readText(dir / "stats.json"));
  EXPECT_EQ(stats["frames"], 3);
  EXPECT_EQ(stats["mesh_reads"], 3) << "each step read once (all kept in memory)";
  EXPECT_EQ(stats["meshes_prepared"], 3);
  const int order[3] = {0, 1, 2};  // by time: step_0 (t 0), step_1 (0.5), step_2 (2)
  double previous = -1.0;
  for (int k = 0; k < 3; ++k) {
    // The step alone, through the library (a process less per step): its file read as
    // `render FILE` reads it, the hand-written ramp, the same camera and unit distance.
    const std::string alone = (dir / ("alone_" + std::to_string(k) + ".exr")).string();
    SceneSpec spec = orbitSpec(BackendKind::kWalk);
    spec.mesh = (dir / ("step_" + std::to_string(order[k]) + ".vtu")).string();
    spec.tfPath = (dir / "ramp.json").string();
    spec.unitDistance = 0.2;
    const Scene scene = loadScene(spec);
    writeImage(alone, renderScene(scene).image, scene.background, false);
    const Image frame = readImage((dir / ("frame_" + std::to_string(k) + ".exr")).string());
    const Image single = readImage(alone);
    EXPECT_LE(maxDifference(frame, single), 1e-6) << "step " << k;
    // The range is fixed: later steps (larger values, more opaque) are brighter.
    EXPECT_GT(sum(frame), previous) << "step " << k;
    previous = sum(frame);
  }
  // A frame keeps its step's scene (that step's file, the series' transfer function).
  ASSERT_EQ(run("render --quiet --scene " + (dir / "frame_1.exr").string() + " --out " +
                (dir / "again.exr").string()),
            0);
  EXPECT_EQ(readImage((dir / "frame_1.exr").string()).rgba,
            readImage((dir / "again.exr").string()).rgba);
}

// DataSets of one timestep are the parts of one step: two parts at time 0 (the grid and a
// copy beside it) and one at time 1 give two frames, the first of both parts' tets.
TEST(TimeSeries, ThePartsOfAStepAreOneMesh) {
  const fs::path dir = tempDir("parts");
  const TetMesh grid = gridMesh();
  std::vector<glm::dvec3> moved(grid.positions().begin(), grid.positions().end());
  for (glm::dvec3& p : moved) p.x += 10.0;
  const TetMesh beside(moved, std::vector<Tet>(grid.tets().begin(), grid.tets().end()),
                       std::vector<double>(grid.scalars().begin(), grid.scalars().end()));
  writeVtu((dir / "a.vtu").string(), grid);
  writeVtu((dir / "b.vtu").string(), beside);
  std::ofstream(dir / "parts.pvd")
      << "<VTKFile type=\"Collection\"><Collection>\n"
         "<DataSet timestep=\"0\" part=\"0\" file=\"a.vtu\"/>\n"
         "<DataSet timestep=\"0\" part=\"1\" file=\"b.vtu\"/>\n"
         "<DataSet timestep=\"1\" part=\"0\" file=\"a.vtu\"/>\n"
         "</Collection></VTKFile>\n";
  ASSERT_EQ(run("render " + (dir / "parts.pvd").string() + " --size 24x16 --quiet --out " +
                    (dir / "f_%d.png").string() + " --stats " + (dir / "stats.json").string(),
                dir / "log"),
            0)
      << readText(dir / "log");
  const json stats = json::parse(readText(dir / "stats.json"));
  ASSERT_EQ(stats["frames"], 2);
  EXPECT_EQ(stats["steps"][0]["files"].size(), 2u);
  EXPECT_EQ(stats["steps"][0]["tets"], 2 * grid.tetCount());
  EXPECT_EQ(stats["steps"][1]["tets"], grid.tetCount());
  EXPECT_EQ(stats["mesh_reads"], 3);
  EXPECT_TRUE(fs::exists(dir / "f_1.png"));
  EXPECT_FALSE(fs::exists(dir / "f_2.png"));
}

// Each bad .pvd: a non-zero exit and one line naming the file and the line or value.
TEST(TimeSeries, ABadCollectionIsAnErrorNamingTheFileAndLine) {
  const fs::path dir = tempDir("bad_pvd");
  writeVtu((dir / "piece.vtu").string(), gridMesh());
  const std::string head = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\">\n<Collection>\n";
  const std::string tail = "</Collection>\n</VTKFile>\n";
  const struct {
    const char* name;
    std::string text;
    std::string expected;
  } cases[] = {
      {"missing.pvd",
       head +
           "<DataSet timestep=\"0\" file=\"piece.vtu\"/>\n"
           "<DataSet timestep=\"1\" file=\"gone.vtu\"/>\n" +
           tail,
       "missing.pvd: line 5: file 'gone.vtu' does not exist"},
      {"xml.pvd", head + "<DataSet timestep=\"0\" file=\"piece.vtu\"\n" + tail, "xml.pvd: line "},
      {"empty.pvd", head + tail, "empty.pvd: line 3: the Collection lists no DataSet"},
      {"time.pvd", head + "<DataSet timestep=\"soon\" file=\"piece.vtu\"/>\n" + tail,
       "time.pvd: line 4: timestep 'soon' is not a number"},
      {"nofile.pvd", head + "<DataSet timestep=\"0\"/>\n" + tail,
       "nofile.pvd: line 4: DataSet has no file"},
      {"notpvd.pvd", "<VTKFile type=\"UnstructuredGrid\"></VTKFile>\n",
       "notpvd.pvd: not a VTKFile of type Collection"},
  };
  for (const auto& c : cases) {
    std::ofstream(dir / c.name) << c.text;
    ASSERT_NE(run("render " + (dir / c.name).string() + " --size 16x16 --out " +
                      (dir / "f_%d.png").string(),
                  dir / "log"),
              0)
        << c.name;
    const std::string log = readText(dir / "log");
    EXPECT_NE(log.find(c.expected), std::string::npos) << c.name << ": " << log;
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
    EXPECT_FALSE(fs::exists(dir / "f_0.png")) << c.name;
  }
}

}  // namespace
}  // namespace tet
