// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender compare`: the same view through every backend; segment sets, images and times
// compared, every disagreement settled by the exact intersection.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>

#include "apps/commands.h"
#include "apps/progress.h"
#include "apps/scene.h"
#include "tetrender/compare.h"
#include "tetrender/run_stats.h"

namespace tet {
namespace {

std::vector<cli::OptionSpec> compareOptionSpecs() {
  std::vector<cli::OptionSpec> specs;
  for (auto& s : sceneOptionSpecs())
    if (s.name != "backend") specs.push_back(s);  // compare runs them all
  specs.push_back({"json", "FILE", "write the report as JSON", ""});
  specs.push_back({"pixel", "X,Y",
                   "compare one pixel: every backend's segments, the disagreements, and an "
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

void printDisagreement(const SegmentDisagreement& d, const SegmentComparison& c) {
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

}  // namespace

int compareCommand(const std::vector<std::string>& words) {
  const auto specs = compareOptionSpecs();
  const cli::Args args(words, specs, 1);
  if (args.has("help")) {
    std::cout << cli::helpText(
        "tetrender compare [MESH] [render options] [--json FILE] [--pixel X,Y]",
        "Renders the same view with every backend there is (projection, bvh, and walk once it\n"
        "exists) and compares them: per pixel, the tets one backend found and another did not,\n"
        "each settled by the exact (CGAL) ray-tet intersection as a real segment missed, a\n"
        "false segment, or a zero-length touch; the image difference against the first\n"
        "backend (RMSE in 8-bit levels, max abs, docs/conventions.md §7); each backend's\n"
        "prepare and trace time; and, on a sample of pixels, every backend against the\n"
        "exhaustive exact reference.\n"
        "Exit status 0 when all agree up to zero-length touches, 1 otherwise.",
        specs);
    return 0;
  }
  const bool quiet = args.has("quiet");
  CompareOptions options;
  options.maxListed = size_t(args.getInt("list", 0, 1000000).value_or(20));
  options.pixel = args.getPair("pixel");
  options.referenceStride = args.getInt("reference-stride", 0, 1 << 16).value_or(16);
  const auto& pixel = options.pixel;
  const Scene scene = loadScene(args);
  std::unique_ptr<ProgressBar> bar;
  std::string barFor;
  std::mutex barMutex;
  options.progress = [&](const char* backend, size_t done, size_t total) {
    std::lock_guard lock(barMutex);
    if (barFor != backend) {
      if (bar) bar->finish();
      barFor = backend;
      bar = std::make_unique<ProgressBar>(std::string("tracing (") + backend + ")", !quiet);
    }
    bar->update(done, total);
  };
  const CompareResult result = withFlagNames([&] { return compareBackends(scene, options); });
  if (bar) bar->finish();
  const nlohmann::json& report = result.report;
  const SegmentComparison& cmp = result.segments;

  if (!quiet) {
    const Camera camera(scene.camera);
    std::printf("compare: %s, %zu tets, %dx%d, integrator %s, %d threads\n",
                scene.meshLabel.c_str(), scene.mesh.tetCount(), camera.width(), camera.height(),
                integratorName(scene.integrator.kind), report["threads"].get<int>());
    for (const auto& u : result.unavailable) std::printf("  skipped %s\n", u.c_str());
    std::printf("%-11s %10s %10s %10s %10s %14s %10s %14s\n", "backend", "prepare_s", "build_s",
                "trace_s", "kept", "culled op/view", "rays", "segments/ray");
    for (const BackendRun& r : result.runs) {
      const SourceStats& s = r.source->stats();
      std::printf("%-11s %10.4f %10.4f %10.4f %10llu %7llu/%-6llu %10llu %14.4f\n",
                  r.source->name(), r.prepareSeconds, s.buildSeconds, r.trace.traceSeconds,
                  (unsigned long long)s.tetsKept, (unsigned long long)s.tetsCulledOpacity,
                  (unsigned long long)s.tetsCulledView, (unsigned long long)r.trace.rays,
                  r.trace.rays ? double(r.trace.segments) / r.trace.rays : 0.0);
    }
    if (report.contains("image_difference"))
      for (const auto& d : report["image_difference"])
        std::printf("image %s vs %s: RMSE %.6g 8-bit levels, max abs %.6g\n",
                    d["backend"].get<std::string>().c_str(),
                    d["against"].get<std::string>().c_str(), d["rmse_8bit"].get<double>(),
                    d["max_abs"].get<double>());
    if (pixel) {
      const auto& p = report["pixel"];
      const auto& o = p["ray_origin"];
      const auto& d = p["ray_dir"];
      std::printf("pixel %d,%d ray origin %.17g,%.17g,%.17g dir %.17g,%.17g,%.17g\n", pixel->first,
                  pixel->second, o[0].get<double>(), o[1].get<double>(), o[2].get<double>(),
                  d[0].get<double>(), d[1].get<double>(), d[2].get<double>());
      for (const BackendRun& r : result.runs) {
        const auto& b = p["backends"][r.source->name()];
        std::printf("  %-11s %6zu segments, total length %.17g\n", r.source->name(),
                    b["segments"].get<size_t>(), b["length"].get<double>());
      }
      std::printf("  %-11s %6zu segments, total length %.17g (every contributing tet, CGAL)\n",
                  "exact", p["exact_segments"].get<size_t>(), p["exact_length"].get<double>());
    }
    if (result.reference) {
      const ReferenceCheck& ref = *result.reference;
      const auto& e = report["exact_reference"];
      std::printf(
          "exact reference on %llu pixels (every %d-th, all %zu contributing tets): %llu "
          "segments of total length %.9g (%.2f s)\n",
          (unsigned long long)ref.pixels, options.referenceStride,
          e["contributing_tets"].get<size_t>(), (unsigned long long)ref.exactSegments,
          ref.exactLength, e["seconds"].get<double>());
      for (size_t b = 0; b < result.runs.size(); ++b)
        std::printf("  %-11s missed %llu (length %.6g), extra %llu (of which touches %llu)\n",
                    result.runs[b].source->name(), (unsigned long long)ref.missedCount[b],
                    ref.missedLength[b], (unsigned long long)ref.extraCount[b],
                    (unsigned long long)ref.extraTouches[b]);
    }
    std::printf(
        "segment sets over %llu pixels: %llu common segments (max length difference "
        "%.3g), %llu disagreements in %llu pixels (compared in %.3f s)\n",
        (unsigned long long)cmp.pixels, (unsigned long long)cmp.commonSegments,
        cmp.maxCommonLengthDifference, (unsigned long long)cmp.disagreements,
        (unsigned long long)cmp.pixelsWithDisagreement, report["compare_s"].get<double>());
    if (!cmp.listed.empty()) std::printf("%s disagreements:\n", pixel ? "the pixel's" : "first");
    for (const auto& d : cmp.listed) printDisagreement(d, cmp);
  }
  std::printf("%s\n", cmp.summary().c_str());
  if (auto path = args.get("json")) writeJsonFile(*path, report);
  return result.agrees() ? 0 : 1;
}

}  // namespace tet
