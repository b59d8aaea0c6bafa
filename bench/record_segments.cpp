// SPDX-License-Identifier: AGPL-3.0-or-later
// Records every segment one frame integrates into a segments file (bench/segments_file.h)
// for the integrator benchmarks of bench/walk_bench.cpp. The frame is the perf suite's wave
// view (bench/perf_suite.py: WAVE_VIEW, 512², the walk, unit distance 1, the default early
// termination). Rays go in 8-pixel runs along the rows of 32×32 tiles, so that 8 rays in a
// row of the file are neighbours (a packet for the batch benchmark).
//   record_segments MESH.vtk TF.json OUT.bin
// The file is large (~40 MB for wave_64) and not checked in.
#include <cstdio>
#include <exception>

#include "bench/segments_file.h"
#include "render/compositor.h"
#include "render/exact_integrator.h"
#include "bench/wave_view.h"
#include "tetrender/scene.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: record_segments MESH TF.json OUT.bin\n");
    return 2;
  }
  try {
    tet::SceneSpec spec = tet::bench::waveView(argv[1], argv[2]);
    const tet::Scene scene = tet::loadScene(spec);
    const tet::Camera camera(scene.camera);
    const auto source =
        tet::makeSegmentSource(tet::BackendKind::kWalk, scene.mesh, camera, scene.tf, scene.source);
    const tet::ExactIntegrator exact(scene.tf, scene.integrator.unitDistance);
    tet::bench::SegmentsFile file;
    file.colour = scene.tf.colorKnots();
    file.opacity = scene.tf.opacityKnots();
    file.unitDistance = scene.integrator.unitDistance;
    std::vector<std::vector<tet::Segment>> lists;
    constexpr int kTile = 32;
    for (int y0 = 0; y0 < camera.height(); y0 += kTile) {
      for (int x0 = 0; x0 < camera.width(); x0 += kTile) {
        const tet::TileRect tile{x0, y0, std::min(x0 + kTile, camera.width()),
                                 std::min(y0 + kTile, camera.height())};
        lists.resize(size_t(tile.pixelCount()));
        source->tileSegments(tile, lists);
        for (auto& segs : lists) {
          // The order the trace composites in, up to where early termination stops it.
          std::sort(segs.begin(), segs.end(), tet::segmentBefore);
          tet::Compositor compositor(exact, scene.render.termination);
          uint32_t kept = 0;
          for (const tet::Segment& seg : segs) {
            file.segments.push_back({seg.sEnter, seg.sExit, seg.length()});
            ++kept;
            if (!compositor.add(seg)) break;
          }
          file.perRay.push_back(kept);
        }
      }
    }
    tet::bench::writeSegmentsFile(argv[3], file);
    std::printf("%zu rays, %zu segments -> %s\n", file.perRay.size(), file.segments.size(),
                argv[3]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "record_segments: %s\n", e.what());
    return 1;
  }
  return 0;
}
