// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender render`: parse options, load, prepare, render, write.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "apps/animation_cmd.h"
#include "apps/commands.h"
#include "apps/progress.h"
#include "apps/scene.h"
#include "io/image_io.h"
#include "tetrender/prepared_scene.h"
#include "tetrender/render.h"
#include "tetrender/reports.h"
#include "tetrender/run_stats.h"
#include "tetrender/scene_file.h"

namespace tet {
namespace {

std::vector<cli::OptionSpec> renderOptionSpecs() {
  auto specs = sceneOptionSpecs();
  specs.push_back({"out", "FILE",
                   "output image; format from the extension (.png, .exr, .tif…); it keeps "
                   "its scene in its metadata (tetrender info IMAGE). An animation (--orbit, "
                   "a .pvd): frames DIR/f_%04d.png (printf's %d: the frame from 0), or a "
                   "movie .mp4 or .webm made by ffmpeg",
                   "tetrender.png; an animation tetrender_%04d.png"});
  specs.push_back(
      {"alpha", "", "write RGBA = (C, A) premultiplied instead of C over background", ""});
  specs.push_back(
      {"stats", "FILE.json", "write timings and counts as JSON (docs/conventions.md §8)", ""});
  specs.push_back({"pixel", "X,Y", "trace one pixel, print every segment, write no image", ""});
  specs.push_back({"quiet", "", "print nothing but errors", ""});
  specs.push_back({"help", "", "show this help", ""});
  return specs;
}

int printPixel(const Scene& scene, const SegmentSource& source, const Integrator& integrator, int x,
               int y) {
  const Camera camera(scene.camera);
  if (x < 0 || y < 0 || x >= camera.width() || y >= camera.height()) {
    throw std::runtime_error("--pixel: " + std::to_string(x) + "," + std::to_string(y) +
                             " is outside the " + std::to_string(camera.width()) + "x" +
                             std::to_string(camera.height()) + " image");
  }
  const Ray ray = camera.pixelRay(x, y);
  const PixelTrace trace = tracePixel(source, integrator, scene.render, x, y);
  std::printf("pixel %d,%d ray origin %.17g,%.17g,%.17g dir %.17g,%.17g,%.17g\n", x, y,
              ray.origin.x, ray.origin.y, ray.origin.z, ray.dir.x, ray.dir.y, ray.dir.z);
  std::printf("%zu segments (backend %s)\n", trace.segments.size(), source.name());
  std::printf("%10s %22s %22s %14s %14s %12s %12s\n", "tet", "t_enter", "t_exit", "s_enter",
              "s_exit", "opacity", "luminance");
  for (size_t i = 0; i < trace.segments.size(); ++i) {
    const Segment& s = trace.segments[i];
    const SegmentRadiance& r = trace.radiance[i];
    std::printf("%10u %22.17g %22.17g %14.8g %14.8g %12.6g %12.6g\n", s.tet, s.tEnter, s.tExit,
                s.sEnter, s.sExit, 1.0 - r.transmittance,
                (r.color.r + r.color.g + r.color.b) / 3.0);
  }
  const glm::dvec3 value = trace.color + trace.transmittance * scene.background;
  std::printf("colour %.9g %.9g %.9g  alpha %.9g\n", value.r, value.g, value.b,
              1.0 - trace.transmittance);
  return 0;
}

}  // namespace

int renderCommand(const std::vector<std::string>& words) {
  const auto specs = renderOptionSpecs();
  const cli::Args args(words, specs, 1);
  if (args.has("help")) {
    std::cout << cli::helpText(
        "tetrender render [MESH] [options]",
        "Ray-casts MESH by direct volume rendering with the emission-absorption model\n"
        "(docs/conventions.md §5), and writes an image. MESH is a .vtk (legacy), .vtu or\n"
        ".vts file, a TetGen .node (with .ele beside it), a Gmsh .msh (2.2, 4.1) or Medit\n"
        ".mesh file, a .raw volume, or a closed surface (.off, .stl, .ply, .poly, .smesh)\n"
        "that TetGen tetrahedralizes first. Without MESH it renders the embedded default\n"
        "scene: the fuel injection volume.\n"
        "Animations: --orbit N renders N frames around the target (the mesh read and\n"
        "prepared once), and a ParaView time series MESH.pvd one frame per step (the same\n"
        "camera and transfer function, its range that of all steps unless --tf gives one);\n"
        "--out names the frames (DIR/f_%04d.png) or a movie (.mp4, .webm, through ffmpeg).\n"
        "The progress bar (over every frame of an animation) is drawn only when stderr is\n"
        "a terminal; otherwise a plain line is printed at each tenth of the work\n"
        "(\"tracing 10%\" ...).",
        specs);
    return 0;
  }
  if (const SceneSpec given = sceneSpec(args); isAnimation(given))
    return renderAnimation(args, given);

  const std::string out = args.get("out").value_or("tetrender.png");
  const bool quiet = args.has("quiet");
  const auto pixel = args.getPair("pixel");
  if (!pixel) checkImageWritable(out);  // fail before any work, write nothing

  ProcessMemory process;
  process.atStart = anonymousResidentBytes();  // before the mesh: heap, runtime
  SceneSpec spec;
  const Scene scene = loadScene(args, &spec);
  if (pixel) {
    const ThreadLimit limit(scene.threads);
    const PreparedScene prepared = prepare(scene, scene.mesh);
    return printPixel(scene, *prepared.source, prepared.integrator(), pixel->first, pixel->second);
  }

  ProgressBar bar("tracing", !quiet);
  const RenderResult result =
      renderScene(scene, [&bar](size_t done, size_t total) { bar.update(done, total); });
  bar.finish();

  // The image keeps its scene: `tetrender render --scene IMAGE` renders it again.
  writeImage(out, result.image, scene.background, args.has("alpha"), sceneImageTexts(spec, scene));
  if (auto statsPath = args.get("stats")) {
    process.codeAndLibraries = fileResidentBytes();
    nlohmann::json j = renderStatsJson(scene, result, process);
    j["peak_rss_mb"] = peakRssMb();
    writeJsonFile(*statsPath, j);
  }
  if (!quiet) {
    std::printf(
        "wrote %s (%dx%d): %s, %zu tets (%llu kept), load %.3f s, prepare %.3f s, "
        "trace %.3f s\n",
        std::filesystem::absolute(out).lexically_normal().c_str(), result.image.width,
        result.image.height, scene.meshLabel.c_str(), scene.mesh.tetCount(),
        (unsigned long long)result.source.tetsKept, scene.loadSeconds, result.prepareSeconds,
        result.trace.traceSeconds);
  }
  return 0;
}

}  // namespace tet
