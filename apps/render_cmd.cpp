// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender render`: parse options, load, prepare, render, write.
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "apps/commands.h"
#include "apps/progress.h"
#include "apps/run_stats.h"
#include "apps/scene.h"
#include "io/image_io.h"

namespace tet {
namespace {

std::vector<cli::OptionSpec> renderOptionSpecs() {
  auto specs = sceneOptionSpecs();
  specs.push_back({"out", "FILE", "output image; format from the extension (.png, .exr, .tif…)",
                   "tetrender.png"});
  specs.push_back(
      {"alpha", "", "write RGBA = (C, A) premultiplied instead of C over background", ""});
  specs.push_back(
      {"stats", "FILE.json", "write timings and counts as JSON (docs/conventions.md §8)", ""});
  specs.push_back({"pixel", "X,Y", "trace one pixel, print every crossing, write no image", ""});
  specs.push_back({"quiet", "", "print nothing but errors", ""});
  specs.push_back({"help", "", "show this help", ""});
  return specs;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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
  std::printf("%zu crossings (backend %s)\n", trace.segments.size(), source.name());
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
        "scene: the fuel injection volume. The progress bar is drawn only when stderr is\n"
        "a terminal; otherwise a plain line is printed at each tenth of the work\n"
        "(\"tracing 10%\" ...).",
        specs);
    return 0;
  }
  const std::string out = args.get("out").value_or("tetrender.png");
  const bool quiet = args.has("quiet");
  const auto pixel = args.getPair("pixel");
  if (!pixel) checkImageWritable(out);  // fail before any work, write nothing

  Scene scene = loadScene(args);
  const int threads = scene.threads > 0 ? scene.threads : tbb::info::default_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));

  const auto prepareStart = std::chrono::steady_clock::now();
  const Camera camera(scene.camera);
  const auto source = makeSegmentSource(scene.backend, scene.mesh, camera, scene.tf, scene.source);
  const Integrator integrator = makeIntegrator(scene.integrator, scene.tf);
  const double prepareSeconds = secondsSince(prepareStart);

  if (pixel) return printPixel(scene, *source, integrator, pixel->first, pixel->second);

  ProgressBar bar("tracing", !quiet);
  scene.render.progress = [&bar](size_t done, size_t total) { bar.update(done, total); };
  TraceStats trace;
  const Image image = render(camera, *source, integrator, scene.render, &trace);
  scene.render.progress = nullptr;
  bar.finish();

  writeImage(out, image, scene.background, args.has("alpha"));
  if (auto statsPath = args.get("stats")) {
    const SourceStats& s = source->stats();
    nlohmann::json j = {
        {"mesh", scene.meshLabel},
        {"vertices", scene.mesh.vertexCount()},
        {"tets", scene.mesh.tetCount()},
        {"width", camera.width()},
        {"height", camera.height()},
        {"backend", source->name()},
        {"integrator", integratorName(scene.integrator.kind)},
        {"samples", scene.integrator.samples},
        {"threads", threads},
        {"load_s", scene.loadSeconds},
        {"prepare_s", prepareSeconds},
        {"trace_s", trace.traceSeconds},
        {"rays", trace.rays},
        {"segments", trace.segments},
        {"segments_integrated", trace.integrated},
        {"walk_steps", trace.steps},
        {"rays_per_s", trace.traceSeconds > 0 ? trace.rays / trace.traceSeconds : 0.0},
        {"segments_per_s", trace.traceSeconds > 0 ? trace.segments / trace.traceSeconds : 0.0},
        {"build_s", s.buildSeconds},
        {"tets_kept", s.tetsKept},
        {"tets_culled_opacity", s.tetsCulledOpacity},
        {"tets_culled_degenerate", s.tetsCulledDegenerate},
        {"tets_culled_view", s.tetsCulledView},
        {"structure_mb", double(s.memoryBytes) / (1024.0 * 1024.0)},
        {"unit_distance", scene.integrator.unitDistance},
        {"peak_rss_mb", peakRssMb()},
    };
    writeJsonFile(*statsPath, j);
  }
  if (!quiet) {
    std::printf(
        "wrote %s (%dx%d): %s, %zu tets (%llu kept), load %.3f s, prepare %.3f s, "
        "trace %.3f s\n",
        std::filesystem::absolute(out).lexically_normal().c_str(), camera.width(), camera.height(),
        scene.meshLabel.c_str(), scene.mesh.tetCount(),
        (unsigned long long)source->stats().tetsKept, scene.loadSeconds, prepareSeconds,
        trace.traceSeconds);
  }
  return 0;
}

}  // namespace tet
