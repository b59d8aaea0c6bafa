// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetrender bench`: speed against error of every integrator on one scene (docs/conventions.md §7).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "apps/commands.h"
#include "apps/progress.h"
#include "apps/scene.h"
#include "apps/svg_plot.h"
#include "io/image_io.h"
#include "render/image_metrics.h"
#include "tetrender/prepared_scene.h"

namespace tet {
namespace {

std::vector<cli::OptionSpec> benchOptionSpecs() {
  auto specs = sceneOptionSpecs();
  specs.push_back(
      {"runs", "K", "timed runs per setting, after one warm-up; medians reported", "3"});
  specs.push_back({"samples-list", "N,N,…", "samples per tetrahedron to try", "1,2,4,8,16,32,64"});
  specs.push_back({"table-sizes", "N,N,…", "pre-integration table sizes to try", "32,64,128,256"});
  specs.push_back({"csv", "FILE", "write the table as CSV", ""});
  specs.push_back({"plot", "FILE.svg", "draw trace time against error (log–log) as SVG", ""});
  specs.push_back({"out-dir", "DIR", "write every image there as PNG", ""});
  specs.push_back({"quiet", "", "print nothing but errors", ""});
  specs.push_back({"help", "", "show this help", ""});
  return specs;
}

std::vector<int> parseIntList(const cli::Args& args, const std::string& name,
                              const std::string& fallback, int lo, int hi) {
  const std::string text = args.get(name).value_or(fallback);
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto v = cli::parseDouble(item);
    if (!v || *v != std::floor(*v) || *v < lo || *v > hi)
      throw std::runtime_error("--" + name + ": '" + item + "' is not a whole number in " +
                               std::to_string(lo) + ".." + std::to_string(hi));
    out.push_back(int(*v));
  }
  if (out.empty()) throw std::runtime_error("--" + name + ": empty list");
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct BenchRow {
  std::string integrator;
  int setting = 0;  // samples N or table size; 0 for exact
  double prepareSeconds = 0.0, traceSeconds = 0.0;
  ImageError error;
  double segmentBound = -1.0;  // preintegrated: stated per-segment colour bound, linear
  uint64_t integrated = 0;
  Image image;
  std::string label() const {
    if (integrator == "samples") return "N=" + std::to_string(setting);
    if (integrator == "preintegrated") return "table " + std::to_string(setting);
    return "";
  }
};

// Every setting: one warm-up render each, then `runs` passes over all settings, each
// timing a build of the integrator ("prepare") and a render ("trace"). Interleaving the
// settings (and reversing the order on odd passes) spreads any load from other processes
// over all of them alike instead of over whichever setting ran at the time. The last
// image of each setting is kept.
std::vector<BenchRow> measureAll(const Scene& scene, const Camera& camera,
                                 const SegmentSource& source,
                                 const std::vector<IntegratorSettings>& settings, int runs,
                                 double maxSegment, ProgressBar& bar) {
  std::vector<BenchRow> rows(settings.size());
  std::vector<std::vector<double>> prepare(settings.size()), trace(settings.size());
  const size_t total = settings.size() * size_t(runs + 1);
  size_t done = 0;
  for (size_t i = 0; i < settings.size(); ++i) {
    const IntegratorSettings& s = settings[i];
    rows[i].integrator = integratorName(s.kind);
    rows[i].setting = s.kind == IntegratorKind::kSamples         ? s.samples
                      : s.kind == IntegratorKind::kPreintegrated ? s.tableSize
                                                                 : 0;
    const Integrator warm = makeIntegrator(s, scene.tf);
    render(camera, source, warm, scene.render);
    bar.update(++done, total);
  }
  for (int k = 0; k < runs; ++k) {
    for (size_t n = 0; n < settings.size(); ++n) {
      const size_t i = k % 2 ? settings.size() - 1 - n : n;
      const auto start = std::chrono::steady_clock::now();
      const Integrator integrator = makeIntegrator(settings[i], scene.tf);
      prepare[i].push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      TraceStats stats;
      rows[i].image = render(camera, source, integrator, scene.render, &stats);
      trace[i].push_back(stats.traceSeconds);
      rows[i].integrated = stats.integrated;
      bar.update(++done, total);
    }
  }
  for (size_t i = 0; i < settings.size(); ++i) {
    rows[i].prepareSeconds = median(prepare[i]);
    rows[i].traceSeconds = median(trace[i]);
    if (settings[i].kind == IntegratorKind::kPreintegrated) {
      rows[i].segmentBound =
          PreintegratedIntegrator(scene.tf, settings[i].unitDistance, settings[i].tableSize)
              .errorBound(maxSegment)
              .color;
    }
  }
  return rows;
}

// No segment of a tet is longer than its longest edge.
double longestEdge(const TetMesh& mesh) {
  double longest = 0.0;
  for (size_t t = 0; t < mesh.tetCount(); ++t) {
    const auto p = mesh.tetPoints(t);
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) longest = std::max(longest, glm::length(p[a] - p[b]));
  }
  return longest;
}

void writeTextFile(const std::string& path, const std::string& text) {
  const std::filesystem::path target(path);
  const std::filesystem::path tmp =
      (target.has_parent_path() ? target.parent_path() : std::filesystem::path(".")) /
      (".tmp-" + std::to_string(::getpid()) + "-" + target.filename().string());
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error(path + ": cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot write");
  }
}

void checkFolder(const std::string& option, const std::string& path) {
  const std::filesystem::path p(path);
  const auto folder = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(folder))
    throw std::runtime_error("--" + option + ": folder '" + folder.string() + "' does not exist");
}

std::string csvText(const std::vector<BenchRow>& rows) {
  std::ostringstream csv;
  // crossing_bound_levels: segment_bound_levels's old name, kept for one release
  // (docs/conventions.md §8).
  csv << "integrator,setting,prepare_s,trace_s,rmse_levels,max_levels,segment_bound_levels,"
         "segments_integrated,crossing_bound_levels\n";
  char buf[256];
  for (const BenchRow& r : rows) {
    const std::string bound = r.segmentBound < 0 ? "" : std::to_string(255.0 * r.segmentBound);
    std::snprintf(buf, sizeof buf, "%s,%d,%.6f,%.6f,%.6g,%.6g,%s,%llu,%s\n", r.integrator.c_str(),
                  r.setting, r.prepareSeconds, r.traceSeconds, r.error.rmseLevels(),
                  r.error.maxLevels(), bound.c_str(), (unsigned long long)r.integrated,
                  bound.c_str());
    csv << buf;
  }
  return csv.str();
}

std::string plotSvg(const Scene& scene, const Camera& camera, const std::vector<BenchRow>& rows) {
  LogLogPlot plot;
  plot.title = "Speed against error: " + scene.meshLabel + ", " + std::to_string(camera.width()) +
               "x" + std::to_string(camera.height());
  plot.xLabel = "trace time (s, median)";
  plot.yLabel = "RMSE against exact (8-bit levels)";
  PlotSeries samples{"samples (N per tet)", "#d62728", {}, {}, {}};
  PlotSeries pre{"preintegrated (table size)", "#1f77b4", {}, {}, {}};
  for (const BenchRow& r : rows) {
    PlotSeries* s = r.integrator == "samples"         ? &samples
                    : r.integrator == "preintegrated" ? &pre
                                                      : nullptr;
    if (!s) {
      plot.floorMarks.push_back({r.traceSeconds, "exact (error 0)"});
      continue;
    }
    s->x.push_back(r.traceSeconds);
    s->y.push_back(r.error.rmseLevels());
    s->labels.push_back(r.label());
  }
  plot.series = {samples, pre};
  plot.yLines.push_back({1.0, "one 8-bit level"});
  return renderSvg(plot);
}

}  // namespace

int benchCommand(const std::vector<std::string>& words) {
  const auto specs = benchOptionSpecs();
  const cli::Args args(words, specs, 1);
  if (args.has("help")) {
    std::cout << cli::helpText(
        "tetrender bench [MESH] [render options] [--runs K] [--csv FILE] [--plot FILE.svg]",
        "Renders one scene (MESH, or the default scene) with every integrator: exact (the\n"
        "reference), samples for each N of --samples-list, preintegrated for each size of\n"
        "--table-sizes. One warm-up per setting, then K passes over all settings\n"
        "(interleaved, so that load from other processes hits all alike); prints the median\n"
        "prepare time (building the integrator: tables) and trace time, and the error of the\n"
        "image against the exact image (RMSE over RGB and max, in 8-bit levels;\n"
        "docs/conventions.md §7).\n"
        "The backend is built once and shared (its build time is printed). --integrator,\n"
        "--samples and --table-size are ignored: bench sweeps them.",
        specs);
    return 0;
  }
  const int runs = args.getInt("runs", 1, 1000).value_or(3);
  const auto samplesList = parseIntList(args, "samples-list", "1,2,4,8,16,32,64", 1, 1 << 20);
  const auto tableSizes =
      parseIntList(args, "table-sizes", "32,64,128,256", 2, PreintegratedIntegrator::kMaxTableSize);
  const auto csvPath = args.get("csv");
  const auto plotPath = args.get("plot");
  const auto outDir = args.get("out-dir");
  const bool quiet = args.has("quiet");
  if (csvPath) checkFolder("csv", *csvPath);
  if (plotPath) {
    checkFolder("plot", *plotPath);
    if (std::filesystem::path(*plotPath).extension() != ".svg")
      throw std::runtime_error("--plot: '" + *plotPath + "' must end in .svg");
  }
  if (outDir && !std::filesystem::is_directory(*outDir))
    throw std::runtime_error("--out-dir: '" + *outDir + "' is not a folder");

  Scene scene = loadScene(args);
  const ThreadLimit limit(scene.threads);
  const int threads = limit.threads();
  const PreparedScene prepared = prepare(scene, scene.mesh);
  const Camera& camera = prepared.camera;
  const auto& source = prepared.source;
  if (!quiet) {
    std::printf(
        "bench: %s, %zu tets (%llu kept), %dx%d, backend %s (built in %.3f s), "
        "%d threads, %d runs per setting, unit distance %.6g\n",
        scene.meshLabel.c_str(), scene.mesh.tetCount(),
        (unsigned long long)source->stats().tetsKept, camera.width(), camera.height(),
        source->name(), source->stats().buildSeconds, threads, runs, scene.integrator.unitDistance);
  }

  const double maxSegment = longestEdge(scene.mesh);
  std::vector<IntegratorSettings> settings;
  IntegratorSettings base = scene.integrator;
  base.kind = IntegratorKind::kExact;
  settings.push_back(base);
  base.kind = IntegratorKind::kSamples;
  for (int n : samplesList) {
    base.samples = n;
    settings.push_back(base);
  }
  base.kind = IntegratorKind::kPreintegrated;
  for (int t : tableSizes) {
    base.tableSize = t;
    settings.push_back(base);
  }
  std::vector<BenchRow> rows;
  {
    ProgressBar bar("bench", !quiet);
    rows = measureAll(scene, camera, *source, settings, runs, maxSegment, bar);
  }
  const Image& reference = rows.front().image;
  for (BenchRow& r : rows) r.error = imageError(r.image, reference, scene.background);

  if (!quiet) {
    std::printf("%-14s %-11s %10s %10s %12s %11s %14s\n", "integrator", "setting", "prepare_s",
                "trace_s", "rmse_levels", "max_levels", "bound_levels");
    for (const BenchRow& r : rows) {
      char bound[32] = "";
      if (r.segmentBound >= 0) std::snprintf(bound, sizeof bound, "%.4g", 255.0 * r.segmentBound);
      std::printf("%-14s %-11s %10.4f %10.4f %12.4g %11.4g %14s\n", r.integrator.c_str(),
                  r.label().c_str(), r.prepareSeconds, r.traceSeconds, r.error.rmseLevels(),
                  r.error.maxLevels(), bound);
    }
    std::printf(
        "bound_levels: preintegrated's stated per-segment colour error bound, 8-bit "
        "levels, for segments up to the longest tet edge (%.4g)\n",
        maxSegment);
    // The trade-off in one line: which sampling settings `exact` (error 0 by definition)
    // beats on time as well, and which are faster than it, with the time ratio.
    const BenchRow& exact = rows.front();
    std::string faster, slower;
    for (const BenchRow& r : rows) {
      if (r.integrator != "samples") continue;
      char item[64];
      std::snprintf(item, sizeof item, "%s (%.2fx)", r.label().c_str(),
                    exact.traceSeconds / r.traceSeconds);
      std::string& list = exact.traceSeconds <= r.traceSeconds ? faster : slower;
      list += (list.empty() ? "" : ", ") + std::string(item);
    }
    std::printf(
        "exact against samples (trace time exact/samples): as fast or faster than %s; "
        "slower than %s\n",
        faster.empty() ? "none" : faster.c_str(), slower.empty() ? "none" : slower.c_str());
  }
  if (csvPath) writeTextFile(*csvPath, csvText(rows));
  if (plotPath) writeTextFile(*plotPath, plotSvg(scene, camera, rows));
  if (outDir) {
    for (const BenchRow& r : rows) {
      std::string name = r.integrator + (r.setting ? "_" + std::to_string(r.setting) : "");
      writeImage((std::filesystem::path(*outDir) / (name + ".png")).string(), r.image,
                 scene.background, false);
    }
  }
  return 0;
}

}  // namespace tet
