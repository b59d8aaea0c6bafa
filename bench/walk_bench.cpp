// SPDX-License-Identifier: AGPL-3.0-or-later
// Micro-benchmarks of the fast path: one walk step, the ray–tet exit-face test, and each
// integrator per crossing. Run:
//   ./build/bench/walk_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Counters: ns per step (walk), ns per call (clipTet, integrators), one thread.
#include <benchmark/benchmark.h>
#include <oneapi/tbb/global_control.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "bench/segments_file.h"
#include "bench/legacy_exact_integrator.h"
#include "mesh/grid.h"
#include "render/integrator.h"
#include "render/ray_tet.h"
#include "render/segment_source.h"
#include "render/walk_mesh.h"

namespace {

// An n³-point alt5 grid spanning [0, 47]³ with a smooth field in [0, 1], built once per n
// (n = 48: 518,915 tets; n = 12: 6,655 tets, small enough to stay in cache).
struct GridCase {
  std::unique_ptr<tet::TetMesh> mesh;
  std::shared_ptr<const tet::WalkMesh> walk;
};
const GridCase& grid(uint32_t n) {
  static std::map<uint32_t, GridCase> cache;
  GridCase& c = cache[n];
  if (c.mesh) return c;
  c.mesh = std::make_unique<tet::TetMesh>([n] {
    const tet::GridDims d{n, n, n};
    auto points = tet::regularGridPoints(d, glm::dvec3(0), glm::dvec3(47.0 / (n - 1)));
    std::vector<double> scalars(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const glm::dvec3 p = points[i] / 47.0;
      scalars[i] = 0.5 + 0.5 * std::sin(6.0 * p.x) * std::cos(5.0 * p.y) * std::sin(4.0 * p.z + 1);
    }
    return tet::gridToTetMesh(d, std::move(points), std::move(scalars), tet::GridSplit::kAlt5);
  }());
  c.walk = std::make_shared<const tet::WalkMesh>(*c.mesh);
  return c;
}

tet::Camera benchCamera(int size) {
  tet::CameraSpec spec;
  spec.eye = {80.0, 60.0, 70.0};
  spec.target = glm::dvec3(23.5);
  spec.up = {0, 0, 1};
  spec.fovDeg = 30.0;
  spec.width = spec.height = size;
  return tet::Camera(spec);
}

// A whole tile traced by the walk, one thread; reports ns per step and per crossing.
// Arg 0: every tet visible, the crossings only collected (the bare step: no integration or
// compositing); 1: samples N = 1 (the cheapest integration); 2: exact. Arg 1: grid points
// per axis. A run that steps through nothing is an error, not a number.
void BM_WalkStep(benchmark::State& state) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const int mode = int(state.range(0));
  const GridCase& g = grid(uint32_t(state.range(1)));
  const tet::TransferFunction tf({{0.0, {1, 0.5, 0.2}}, {1.0, {0.2, 0.5, 1}}},
                                 {{0.0, 0.02}, {1.0, 0.02}});
  const tet::Camera camera = benchCamera(256);
  tet::SourceOptions options;
  options.walkMesh = g.walk;
  const auto source = tet::makeSegmentSource(tet::BackendKind::kWalk, *g.mesh, camera, tf, options);
  tet::IntegratorSettings settings;
  settings.kind = mode == 2 ? tet::IntegratorKind::kExact : tet::IntegratorKind::kSamples;
  settings.samples = 1;
  settings.unitDistance = 1.0;
  const tet::Integrator integrator = tet::makeIntegrator(settings, tf);
  tet::Image image(camera.width(), camera.height());
  tet::TraceScratch scratch;
  tet::TraceCounts counts;
  const tet::TileRect tile{96, 96, 160, 160};  // 64×64 rays through the middle
  const auto& rays = dynamic_cast<const tet::RaySegmentSource&>(*source);
  std::vector<tet::Segment> out;
  for (auto _ : state) {
    if (mode == 0) {
      for (int y = tile.y0; y < tile.y1; ++y) {
        for (int x = tile.x0; x < tile.x1; ++x) {
          out.clear();
          rays.raySegments(camera.pixelRay(x, y), out);
          counts.steps += out.size();  // every tet is visible: one crossing per step
          benchmark::DoNotOptimize(out.data());
        }
      }
    } else {
      source->traceTile(tile, integrator, 0.0, image, scratch, counts);
      benchmark::DoNotOptimize(image.rgba.data());
    }
  }
  if (counts.steps == 0) {
    state.SkipWithError("the walk took no step: nothing was measured");
    return;
  }
  state.counters["ns_per_step"] = benchmark::Counter(
      double(counts.steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["steps_per_ray"] = double(counts.steps) / (double(state.iterations()) * 64 * 64);
  state.counters["fallbacks_per_ray"] =
      double(counts.fallbacks) / (double(state.iterations()) * 64 * 64);
}
BENCHMARK(BM_WalkStep)->ArgsProduct({{0, 1, 2}, {12, 48}})->Unit(benchmark::kMillisecond);

// The exit-face test: clipTet() of one tet against random rays through it.
void BM_ClipTet(benchmark::State& state) {
  const std::array<glm::dvec3, 4> p{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  const std::array<uint32_t, 4> ids{7, 3, 11, 5};
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<tet::Ray> rays(1024);
  for (auto& r : rays) {
    const glm::dvec3 inside(0.2 + 0.1 * u(rng), 0.2 + 0.1 * u(rng), 0.2 + 0.1 * u(rng));
    r.dir = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
    r.origin = inside - 3.0 * r.dir;
  }
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tet::clipTet(rays[i++ & 1023], p, ids));
  }
  state.counters["ns_per_call"] = benchmark::Counter(
      double(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ClipTet);

// One crossing integrated: Arg 0 samples N = 1, 1 exact, 2 preintegrated (table 128).
void BM_IntegratePerSegment(benchmark::State& state) {
  const tet::TransferFunction tf(
      {{0.0, {0.2, 0.3, 0.8}}, {0.4, {0.9, 0.9, 0.9}}, {1.0, {0.8, 0.1, 0.1}}},
      {{0.0, 0.0}, {0.3, 0.1}, {0.6, 0.6}, {1.0, 0.9}});
  tet::IntegratorSettings settings;
  settings.kind = state.range(0) == 0   ? tet::IntegratorKind::kSamples
                  : state.range(0) == 1 ? tet::IntegratorKind::kExact
                                        : tet::IntegratorKind::kPreintegrated;
  settings.samples = 1;
  settings.unitDistance = 1.0;
  const tet::Integrator integrator = tet::makeIntegrator(settings, tf);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<tet::Segment> segs(1024);
  for (auto& s : segs) s = tet::Segment{0, 1.0, 1.0 + 0.4 * u(rng), u(rng), u(rng)};
  size_t i = 0;
  std::visit(
      [&](const auto& integ) {
        for (auto _ : state) benchmark::DoNotOptimize(integ.integrate(segs[i++ & 1023]));
      },
      integrator);
  state.counters["ns_per_crossing"] = benchmark::Counter(
      double(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_IntegratePerSegment)->Arg(0)->Arg(1)->Arg(2);

}  // namespace

namespace {

// The crossings of a real frame (bench/record_segments.cpp writes them: the perf suite's
// wave_64 view, every crossing the walk integrates, with the frame's transfer function),
// from the file named by the environment variable TET_SEGMENTS; null when unset.
const tet::bench::SegmentsFile* recordedSegments(std::string& why) {
  static const std::unique_ptr<tet::bench::SegmentsFile> file = [] {
    const char* path = std::getenv("TET_SEGMENTS");
    if (!path || !*path) return std::unique_ptr<tet::bench::SegmentsFile>();
    return std::make_unique<tet::bench::SegmentsFile>(tet::bench::readSegmentsFile(path));
  }();
  if (!file)
    why =
        "TET_SEGMENTS is not set: record a frame with bench/record_segments MESH TF OUT "
        "and point TET_SEGMENTS at OUT";
  return file.get();
}

// A crossing as the benchmark loops read it: a tet::Segment (40 bytes, as the sources hand it
// over) or the fixture's own 24-byte record, made into a Segment in registers.
inline const tet::Segment& asSegment(const tet::Segment& s) { return s; }
inline tet::Segment asSegment(const tet::bench::RecordedSegment& c) {
  return {0, 0.0, c.length, c.sEnter, c.sExit};
}

// Each integrator on every recorded crossing of the frame, ray by ray, composited front to
// back as the Compositor does; one thread. Arg 0: 0 the old exact integrator (legacy copy:
// series about u = 0, binary search per crossing), 1 exact (stateless: search per
// crossing), 2 exact with the per-ray cursor (what the Compositor does), 3 exact batch
// (8 neighbouring rays in lockstep, a packet; lanes past a ray's end are empty crossings),
// 4 samples N = 1, 5 reading the crossings only (the floor: the loop, the compositing and
// the memory traffic of the fixture), 6 and 7 the batch as 3 with the portable (SSE2) and the
// AVX2 kernel (3 uses the widest the CPU has, ExactIntegrator::batchIsa()), 8 the packets read
// and composited without integrating (the batch's floor, as 5 is the scalar one), 9 the batch
// in the form the walk's packets call (ExactIntegrator::BatchLanes: the eight crossings'
// fields as four aligned rows, the results likewise; the widest kernel), 10 the lane form
// with the AVX2 kernel (what the walk's AVX2 packets call). Arg 1: the
// crossings in memory as 40-byte Segments (0; the 13 M crossings of wave_64 stream 0.5 GB from
// memory per pass, which is most of the floor) or as 24-byte records (1; the batch builds its
// eight Segments on the stack). Counter: ns per real crossing.
template <class Crossing>
void integrateRealSegments(benchmark::State& state, const tet::bench::SegmentsFile& file) {
  const int mode = int(state.range(0));
  static const char* const kLabels[] = {
      "legacy exact",      "exact",        "exact + cursor",   "exact batch (widest)",
      "samples N=1",       "reading only", "exact batch SSE2", "exact batch AVX2",
      "batch reading only", "exact batch, packets' lane form",
      "exact batch, packets' lane form, AVX2"};
  const char* layout = sizeof(Crossing) == sizeof(tet::Segment) ? ", 40 B" : ", 24 B";
  state.SetLabel(std::string(kLabels[mode]) + layout);
  const bool batch = mode == 3 || mode >= 6;
  const bool laneForm = mode == 9 || mode == 10;
  const bool batchFloor = mode == 8;
  const tet::TransferFunction tf(file.colour, file.opacity);
  const tet::legacy::ExactIntegrator legacy(tf, file.unitDistance);
  const tet::ExactIntegrator exact(tf, file.unitDistance);
  const tet::SamplingIntegrator samples(tf, file.unitDistance, 1);
  const tet::BatchIsa isa = mode == 6                ? tet::BatchIsa::kBaseline
                            : mode == 7 || mode == 10 ? tet::BatchIsa::kAvx2
                                                      : exact.batchIsa();
  if (!tet::ExactIntegrator::batchIsaSupported(isa)) {
    state.SkipWithError("this CPU or build has no such batch kernel");
    return;
  }
  if (mode == 3)
    state.SetLabel(std::string(isa == tet::BatchIsa::kAvx512 ? "exact batch (widest: AVX-512)"
                               : isa == tet::BatchIsa::kAvx2 ? "exact batch (widest: AVX2)"
                                                             : "exact batch (widest: SSE2)") +
                   layout);
  std::vector<Crossing> segs;
  segs.reserve(file.segments.size());
  for (const auto& c : file.segments) {
    if constexpr (sizeof(Crossing) == sizeof(tet::Segment))
      segs.push_back({0, 0.0, c.length, c.sEnter, c.sExit});
    else
      segs.push_back(c);
  }
  constexpr int kLanes = tet::ExactIntegrator::kBatch;
  // Packets: for each group of 8 rays, step-major, 8 crossings a step.
  std::vector<Crossing> packets;
  std::vector<uint32_t> packetSteps;
  if (batch) {
    size_t first = 0;
    for (size_t r = 0; r < file.perRay.size(); r += kLanes) {
      size_t start[kLanes];
      uint32_t count[kLanes] = {}, steps = 0;
      for (int i = 0; i < kLanes; ++i) {
        start[i] = first;
        if (r + i < file.perRay.size()) count[i] = file.perRay[r + i];
        first += count[i];
        steps = std::max(steps, count[i]);
      }
      for (uint32_t k = 0; k < steps; ++k)
        for (int i = 0; i < kLanes; ++i)
          packets.push_back(k < count[i] ? segs[start[i] + k] : Crossing{});
      packetSteps.push_back(steps);
    }
  }
  // The lane form: each step's eight crossings as the packets hold them, built before timing.
  std::vector<tet::ExactIntegrator::BatchLanes> laneSteps;
  if (laneForm) {
    laneSteps.resize(packets.size() / kLanes);
    for (size_t k = 0; k < laneSteps.size(); ++k)
      for (int i = 0; i < kLanes; ++i) {
        const tet::Segment lane = asSegment(packets[k * kLanes + i]);
        laneSteps[k].tEnter[i] = lane.tEnter;
        laneSteps[k].tExit[i] = lane.tExit;
        laneSteps[k].sEnter[i] = lane.sEnter;
        laneSteps[k].sExit[i] = lane.sExit;
      }
  }
  double sink = 0.0;
  for (auto _ : state) {
    if (laneForm) {
      const tet::ExactIntegrator::BatchLanes* step = laneSteps.data();
      for (const uint32_t steps : packetSteps) {
        tet::ExactCursor cursor[kLanes];
        alignas(64) double red[kLanes] = {}, green[kLanes] = {}, blue[kLanes] = {};
        alignas(64) double trans[kLanes] = {1, 1, 1, 1, 1, 1, 1, 1};
        tet::ExactIntegrator::BatchResult out;
        for (uint32_t k = 0; k < steps; ++k, ++step) {
          exact.integrateBatch(isa, *step, cursor, out);
          for (int i = 0; i < kLanes; ++i) {
            red[i] += trans[i] * out.red[i];
            green[i] += trans[i] * out.green[i];
            blue[i] += trans[i] * out.blue[i];
            trans[i] *= out.transmittance[i];
          }
        }
        for (int i = 0; i < kLanes; ++i) sink += green[i] + trans[i];
      }
    } else if (batch) {
      const Crossing* seg = packets.data();
      for (const uint32_t steps : packetSteps) {
        tet::ExactCursor cursor[kLanes];
        glm::dvec3 color[kLanes] = {};
        double trans[kLanes] = {1, 1, 1, 1, 1, 1, 1, 1};
        tet::SegmentRadiance out[kLanes];
        for (uint32_t k = 0; k < steps; ++k, seg += kLanes) {
          if (batchFloor) {
            for (int i = 0; i < kLanes; ++i) {
              const tet::Segment& lane = asSegment(seg[i]);
              out[i] = {glm::dvec3(lane.sEnter), lane.length()};
            }
          } else if constexpr (sizeof(Crossing) == sizeof(tet::Segment)) {
            exact.integrateBatch(isa, seg, cursor, out);
          } else {
            tet::Segment lanes[kLanes];
            for (int i = 0; i < kLanes; ++i) lanes[i] = asSegment(seg[i]);
            exact.integrateBatch(isa, lanes, cursor, out);
          }
          for (int i = 0; i < kLanes; ++i) {
            color[i] += trans[i] * out[i].color;
            trans[i] *= out[i].transmittance;
          }
        }
        for (int i = 0; i < kLanes; ++i) sink += color[i].g + trans[i];
      }
    } else {
      size_t at = 0;
      for (const uint32_t count : file.perRay) {
        glm::dvec3 color(0.0);
        double trans = 1.0;
        tet::ExactCursor cursor;
        for (uint32_t k = 0; k < count; ++k, ++at) {
          const tet::Segment& s = asSegment(segs[at]);
          const tet::SegmentRadiance r =
              mode == 0   ? legacy.integrate(s)
              : mode == 1 ? exact.integrate(s)
              : mode == 2 ? exact.integrate(s, cursor)
              : mode == 4 ? samples.integrate(s)
                          : tet::SegmentRadiance{glm::dvec3(s.sEnter), s.length()};
          color += trans * r.color;
          trans *= r.transmittance;
        }
        sink += color.g + trans;
      }
    }
    benchmark::DoNotOptimize(sink);
  }
  state.counters["ns_per_crossing"] =
      benchmark::Counter(double(segs.size()) * double(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["crossings"] = double(segs.size());
}

void BM_IntegrateRealSegments(benchmark::State& state) {
  std::string why;
  const tet::bench::SegmentsFile* file = recordedSegments(why);
  if (!file) {
    state.SkipWithError(why.c_str());
    return;
  }
  if (state.range(1) == 0)
    integrateRealSegments<tet::Segment>(state, *file);
  else
    integrateRealSegments<tet::bench::RecordedSegment>(state, *file);
}
BENCHMARK(BM_IntegrateRealSegments)
    ->ArgsProduct({benchmark::CreateDenseRange(0, 10, 1), {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
