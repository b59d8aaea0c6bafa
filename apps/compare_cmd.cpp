// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender compare`: the same view through every backend; crossing sets, images and times
// compared, every disagreement settled by the exact intersection.
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/backend_compare.h"
#include "apps/commands.h"
#include "apps/progress.h"
#include "apps/run_stats.h"
#include "apps/scene.h"
#include "render/image_metrics.h"
#include "render/renderer.h"

namespace tet {
namespace {

std::vector<cli::OptionSpec> compareOptionSpecs() {
  std::vector<cli::OptionSpec> specs;
  for (auto& s : sceneOptionSpecs())
    if (s.name != "backend") specs.push_back(s);  // compare runs them all
  specs.push_back({"json", "FILE", "write the report as JSON", ""});
  specs.push_back({"pixel", "X,Y",
                   "compare one pixel: every backend's crossings, the disagreements, and an "
                   "exhaustive exact reference over all tets",
                   ""});
  specs.push_back({"list", "N", "disagreements listed in the report", "20"});
  specs.push_back({"reference-stride", "S",
                   "also check every backend against the exhaustive exact reference (all "
                   "contributing tets, CGAL) on every S-th pixel in x and y; 0 = off",
                   "16"});
  specs.push_back({"quiet", "", "print nothing but errors and the summary line", ""});
  specs.push_back({"help", "", "show this help", ""});
  return specs;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Run {
  std::unique_ptr<SegmentSource> source;
  double prepareSeconds = 0.0;
  TraceStats trace;
  Image image;
};

nlohmann::json disagreementJson(const CrossingDisagreement& d, const CrossingComparison& c) {
  nlohmann::json found = nlohmann::json::array(), lengths = nlohmann::json::object();
  for (size_t b = 0; b < c.backends.size(); ++b) {
    if (d.foundBy & (1u << b)) found.push_back(c.backends[b]);
    lengths[c.backends[b]] = d.lengths[b];
  }
  return {{"x", d.x},
          {"y", d.y},
          {"tet", d.tet},
          {"found_by", found},
          {"lengths", lengths},
          {"exact", exactContactName(d.exact.contact)},
          {"exact_t_enter", d.exact.tEnter},
          {"exact_t_exit", d.exact.tExit},
          {"exact_length", d.exactLength()}};
}

void printDisagreement(const CrossingDisagreement& d, const CrossingComparison& c) {
  std::string found;
  for (size_t b = 0; b < c.backends.size(); ++b) {
    if (!(d.foundBy & (1u << b))) continue;
    char buf[128];
    std::snprintf(buf, sizeof buf, "%s%s (length %.9g)", found.empty() ? "" : ", ",
                  c.backends[b].c_str(), d.lengths[b]);
    found += buf;
  }
  std::printf("  pixel %d,%d tet %u found by %s; exact: %s", d.x, d.y, d.tet, found.c_str(),
              exactContactName(d.exact.contact));
  if (d.exact.contact != ExactContact::kMisses && d.exact.contact != ExactContact::kDegenerate)
    std::printf(" t %.17g .. %.17g, length %.9g", d.exact.tEnter, d.exact.tExit, d.exactLength());
  std::printf("\n");
}

nlohmann::json comparisonJson(const CrossingComparison& c) {
  nlohmann::json missed = nlohmann::json::object(), spurious = nlohmann::json::object();
  for (size_t b = 0; b < c.backends.size(); ++b) {
    missed[c.backends[b]] = {{"count", c.missedCount[b]},
                             {"length", c.missedLength[b]},
                             {"max_length", c.missedMaxLength[b]}};
    spurious[c.backends[b]] = {{"count", c.spuriousCount[b]}, {"length", c.spuriousLength[b]}};
  }
  nlohmann::json listed = nlohmann::json::array();
  for (const auto& d : c.listed) listed.push_back(disagreementJson(d, c));
  return {{"pixels", c.pixels},
          {"pixels_with_disagreement", c.pixelsWithDisagreement},
          {"common_crossings", c.commonCrossings},
          {"max_common_length_difference", c.maxCommonLengthDifference},
          {"disagreements", c.disagreements},
          {"zero_length_touches", c.zeroLengthTouches},
          {"missed", missed},
          {"spurious", spurious},
          {"agree", c.agrees()},
          {"summary", c.summary()},
          {"listed", listed}};
}

}  // namespace

int compareCommand(const std::vector<std::string>& words) {
  const auto specs = compareOptionSpecs();
  const cli::Args args(words, specs, 1);
  if (args.has("help")) {
    std::cout << cli::helpText(
        "tetrender compare [MESH] [render options] [--json FILE] [--pixel X,Y]",
        "Renders the same view with every backend there is (projection, bvh, and walk once it\n"
        "exists) and compares them: per pixel, the tets one backend found and another did not,\n"
        "each settled by the exact (CGAL) ray-tet intersection as a real crossing missed, a\n"
        "false crossing, or a zero-length touch; the image difference against the first\n"
        "backend (RMSE in 8-bit levels, max abs, docs/conventions.md §7); each backend's\n"
        "prepare and trace time; and, on a sample of pixels, every backend against the\n"
        "exhaustive exact reference.\n"
        "Exit status 0 when all agree up to zero-length touches, 1 otherwise.",
        specs);
    return 0;
  }
  const bool quiet = args.has("quiet");
  const size_t maxListed = size_t(args.getInt("list", 0, 1000000).value_or(20));
  const auto pixel = args.getPair("pixel");
  const int stride = args.getInt("reference-stride", 0, 1 << 16).value_or(16);
  Scene scene = loadScene(args);
  const int threads = scene.threads > 0 ? scene.threads : tbb::info::default_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  const Camera camera(scene.camera);
  if (pixel && (pixel->first < 0 || pixel->second < 0 || pixel->first >= camera.width() ||
                pixel->second >= camera.height())) {
    throw std::runtime_error("--pixel: " + std::to_string(pixel->first) + "," +
                             std::to_string(pixel->second) + " is outside the " +
                             std::to_string(camera.width()) + "x" +
                             std::to_string(camera.height()) + " image");
  }

  std::vector<Run> runs;
  std::vector<std::string> unavailable;
  for (const BackendKind kind : kAllBackends) {
    Run run;
    const auto start = std::chrono::steady_clock::now();
    try {
      run.source = makeSegmentSource(kind, scene.mesh, camera, scene.tf, scene.source);
    } catch (const BackendUnavailable& e) {
      unavailable.push_back(std::string(backendName(kind)) + ": " + e.what());
      continue;
    } catch (const std::invalid_argument& e) {
      // A backend that refuses this mesh (the walk, on overlapping tets) is reported and
      // left out; the others are still compared.
      unavailable.push_back(std::string(backendName(kind)) + ": " + e.what());
      continue;
    }
    const Integrator integrator = makeIntegrator(scene.integrator, scene.tf);
    run.prepareSeconds = secondsSince(start);
    if (!pixel) {
      ProgressBar bar(std::string("tracing (") + backendName(kind) + ")", !quiet);
      RenderSettings settings = scene.render;
      settings.progress = [&bar](size_t done, size_t total) { bar.update(done, total); };
      run.image = render(camera, *run.source, integrator, settings, &run.trace);
    }
    runs.push_back(std::move(run));
  }
  std::vector<const SegmentSource*> sources;
  for (const Run& r : runs) sources.push_back(r.source.get());

  const TileRect rect =
      pixel ? TileRect{pixel->first, pixel->second, pixel->first + 1, pixel->second + 1}
            : TileRect{0, 0, camera.width(), camera.height()};
  const auto compareStart = std::chrono::steady_clock::now();
  const CrossingComparison cmp =
      compareCrossings(scene.mesh, camera, sources, pixel ? size_t(1) << 20 : maxListed, rect);
  const double compareSeconds = secondsSince(compareStart);

  nlohmann::json report = {{"mesh", scene.meshLabel},
                           {"vertices", scene.mesh.vertexCount()},
                           {"tets", scene.mesh.tetCount()},
                           {"width", camera.width()},
                           {"height", camera.height()},
                           {"integrator", integratorName(scene.integrator.kind)},
                           {"samples", scene.integrator.samples},
                           {"threads", threads},
                           {"load_s", scene.loadSeconds},
                           {"compare_s", compareSeconds},
                           {"unavailable", unavailable}};
  nlohmann::json backends = nlohmann::json::array();
  for (const Run& r : runs) {
    const SourceStats& s = r.source->stats();
    nlohmann::json b = {{"backend", r.source->name()},
                        {"prepare_s", r.prepareSeconds},
                        {"build_s", s.buildSeconds},
                        {"tets_kept", s.tetsKept},
                        {"tets_culled_opacity", s.tetsCulledOpacity},
                        {"tets_culled_view", s.tetsCulledView},
                        {"tets_culled_degenerate", s.tetsCulledDegenerate},
                        {"structure_mb", double(s.memoryBytes) / (1024.0 * 1024.0)}};
    if (!pixel) {
      b["trace_s"] = r.trace.traceSeconds;
      b["rays"] = r.trace.rays;
      b["segments"] = r.trace.segments;
      b["crossings_per_ray"] = r.trace.rays ? double(r.trace.segments) / r.trace.rays : 0.0;
    }
    backends.push_back(b);
  }
  report["backends"] = backends;

  if (!quiet) {
    std::printf("compare: %s, %zu tets, %dx%d, integrator %s, %d threads\n",
                scene.meshLabel.c_str(), scene.mesh.tetCount(), camera.width(), camera.height(),
                integratorName(scene.integrator.kind), threads);
    for (const auto& u : unavailable) std::printf("  skipped %s\n", u.c_str());
    std::printf("%-11s %10s %10s %10s %10s %14s %10s %14s\n", "backend", "prepare_s", "build_s",
                "trace_s", "kept", "culled op/view", "rays", "crossings/ray");
    for (const Run& r : runs) {
      const SourceStats& s = r.source->stats();
      std::printf("%-11s %10.4f %10.4f %10.4f %10llu %7llu/%-6llu %10llu %14.4f\n",
                  r.source->name(), r.prepareSeconds, s.buildSeconds, r.trace.traceSeconds,
                  (unsigned long long)s.tetsKept, (unsigned long long)s.tetsCulledOpacity,
                  (unsigned long long)s.tetsCulledView, (unsigned long long)r.trace.rays,
                  r.trace.rays ? double(r.trace.segments) / r.trace.rays : 0.0);
    }
  }
  if (!pixel && !runs.empty()) {
    nlohmann::json diffs = nlohmann::json::array();
    for (size_t b = 1; b < runs.size(); ++b) {
      const ImageError d = imageError(runs[b].image, runs[0].image, scene.background);
      diffs.push_back({{"backend", runs[b].source->name()},
                       {"against", runs[0].source->name()},
                       {"rmse_8bit", d.rmseLevels()},
                       {"max_abs", d.maxAbs}});
      if (!quiet)
        std::printf("image %s vs %s: RMSE %.6g 8-bit levels, max abs %.6g\n",
                    runs[b].source->name(), runs[0].source->name(), d.rmseLevels(), d.maxAbs);
    }
    report["image_difference"] = diffs;
  }

  if (pixel) {
    const Ray ray = camera.pixelRay(pixel->first, pixel->second);
    SourceStats ignored;
    const auto tets = contributingTets(scene.mesh, scene.tf, scene.source.cull, ignored);
    const auto reference = exactCrossings(scene.mesh, tets, ray);
    double referenceLength = 0.0;
    for (const auto& [tet, e] : reference) referenceLength += e.tLength;
    nlohmann::json perBackend = nlohmann::json::object();
    if (!quiet)
      std::printf("pixel %d,%d ray origin %.17g,%.17g,%.17g dir %.17g,%.17g,%.17g\n", pixel->first,
                  pixel->second, ray.origin.x, ray.origin.y, ray.origin.z, ray.dir.x, ray.dir.y,
                  ray.dir.z);
    for (const SegmentSource* s : sources) {
      std::vector<std::vector<Segment>> lists(1);
      s->tileSegments(rect, lists);
      double total = 0.0;
      for (const Segment& seg : lists[0]) total += seg.length();
      perBackend[s->name()] = {{"crossings", lists[0].size()}, {"length", total}};
      if (!quiet)
        std::printf("  %-11s %6zu crossings, total length %.17g\n", s->name(), lists[0].size(),
                    total);
    }
    if (!quiet)
      std::printf("  %-11s %6zu crossings, total length %.17g (every contributing tet, CGAL)\n",
                  "exact", reference.size(), referenceLength);
    report["pixel"] = {{"x", pixel->first},
                       {"y", pixel->second},
                       {"backends", perBackend},
                       {"exact_crossings", reference.size()},
                       {"exact_length", referenceLength}};
  }

  bool referenceAgrees = true;
  if (!pixel && stride > 0 && !runs.empty()) {
    SourceStats ignored;
    const auto tets = contributingTets(scene.mesh, scene.tf, scene.source.cull, ignored);
    const auto start = std::chrono::steady_clock::now();
    const ReferenceCheck ref = referenceCheck(scene.mesh, camera, tets, sources, stride);
    const double seconds = secondsSince(start);
    referenceAgrees = ref.agrees();
    nlohmann::json per = nlohmann::json::object();
    for (size_t b = 0; b < runs.size(); ++b)
      per[runs[b].source->name()] = {{"missed", ref.missedCount[b]},
                                     {"missed_length", ref.missedLength[b]},
                                     {"extra", ref.extraCount[b]},
                                     {"extra_touches", ref.extraTouches[b]}};
    report["exact_reference"] = {{"stride", stride},
                                 {"pixels", ref.pixels},
                                 {"exact_crossings", ref.exactCrossings},
                                 {"exact_length", ref.exactLength},
                                 {"backends", per},
                                 {"agree", referenceAgrees},
                                 {"seconds", seconds}};
    if (!quiet) {
      std::printf(
          "exact reference on %llu pixels (every %d-th, all %zu contributing tets): %llu "
          "crossings of total length %.9g (%.2f s)\n",
          (unsigned long long)ref.pixels, stride, tets.size(),
          (unsigned long long)ref.exactCrossings, ref.exactLength, seconds);
      for (size_t b = 0; b < runs.size(); ++b)
        std::printf("  %-11s missed %llu (length %.6g), extra %llu (of which touches %llu)\n",
                    runs[b].source->name(), (unsigned long long)ref.missedCount[b],
                    ref.missedLength[b], (unsigned long long)ref.extraCount[b],
                    (unsigned long long)ref.extraTouches[b]);
    }
  }

  report["crossing_sets"] = comparisonJson(cmp);
  if (!quiet) {
    std::printf(
        "crossing sets over %llu pixels: %llu common crossings (max length difference "
        "%.3g), %llu disagreements in %llu pixels (compared in %.3f s)\n",
        (unsigned long long)cmp.pixels, (unsigned long long)cmp.commonCrossings,
        cmp.maxCommonLengthDifference, (unsigned long long)cmp.disagreements,
        (unsigned long long)cmp.pixelsWithDisagreement, compareSeconds);
    if (!cmp.listed.empty()) std::printf("%s disagreements:\n", pixel ? "the pixel's" : "first");
    for (const auto& d : cmp.listed) printDisagreement(d, cmp);
  }
  std::printf("%s\n", cmp.summary().c_str());
  if (auto path = args.get("json")) writeJsonFile(*path, report);
  return cmp.agrees() && referenceAgrees ? 0 : 1;
}

}  // namespace tet
