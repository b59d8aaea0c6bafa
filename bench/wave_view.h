// SPDX-License-Identifier: AGPL-3.0-or-later
// The perf suite's wave view (bench/perf_suite.py: WAVE_VIEW, 512², unit distance 1) as a
// scene, for the benchmarks that trace that frame by themselves (record_segments,
// trace_bench).
#pragma once

#include <string>

#include "tetrender/scene.h"

namespace tet::bench {

inline SceneSpec waveView(const std::string& mesh, const std::string& tfPath) {
  SceneSpec spec;
  spec.mesh = mesh;
  spec.tfPath = tfPath;
  spec.eye = glm::dvec3(39, 30, 35);
  spec.target = glm::dvec3(0);
  spec.up = glm::dvec3(0, 0, 1);
  spec.fovDeg = 30.0;
  spec.unitDistance = 1.0;
  spec.width = spec.height = 512;
  return spec;
}

}  // namespace tet::bench
