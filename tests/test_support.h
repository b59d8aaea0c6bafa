// SPDX-License-Identifier: AGPL-3.0-or-later
// Shared helpers for the tests: independent reference computations, not code under test.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "mesh/bounds.h"
#include "mesh/tet_mesh.h"
#include "render/ray.h"

namespace tet::testing {

/// The chord of an axis-aligned box along a ray with t >= 0 (slab method): the exact
/// length a watertight renderer must account for.
inline double boxChord(const Ray& ray, const Bounds& box) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (ray.dir[a] == 0.0) {
      if (ray.origin[a] < box.lo[a] || ray.origin[a] > box.hi[a]) return 0.0;
      continue;
    }
    double ta = (box.lo[a] - ray.origin[a]) / ray.dir[a];
    double tb = (box.hi[a] - ray.origin[a]) / ray.dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t1 > t0 ? t1 - t0 : 0.0;
}

/// A triangle as its three vertex indices, sorted.
using Face = std::array<uint32_t, 3>;

/// How many tets hold each face: the count a conformity check is built on (interior faces
/// of a conforming mesh are held by exactly two tets, boundary faces by one).
inline std::map<Face, int> faceUse(const std::vector<Tet>& tets) {
  std::map<Face, int> use;
  for (const Tet& t : tets) {
    for (int skip = 0; skip < 4; ++skip) {
      Face f{};
      for (int k = 0, n = 0; k < 4; ++k)
        if (k != skip) f[n++] = t[k];
      std::sort(f.begin(), f.end());
      ++use[f];
    }
  }
  return use;
}

/// A folder of this test binary's own under the system temporary folder, named by
/// `prefix` and the process id (the first call's prefix names it), removed at exit.
inline std::filesystem::path scratchDir(const std::string& prefix) {
  struct Folder {
    std::filesystem::path path;
    ~Folder() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Folder folder{[&] {
    const auto dir = std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    return dir;
  }()};
  return folder.path;
}

/// Writes `bytes` to `name` in `dir` and returns its path.
inline std::filesystem::path writeFileIn(const std::filesystem::path& dir, const std::string& name,
                                         const std::string& bytes) {
  const auto path = dir / name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

/// The displacement the renderer documents for a ray lying in a face plane (README,
/// "Backends and cross-checking"): the ray is decided as if moved by ε·v1 + ε²·v2, with
/// v1 = dir × g and v2 = dir × v1 for a fixed generic g (another g where dir ∥ g).
/// Written out here from that description, for the exact reference chord.
inline std::pair<glm::dvec3, glm::dvec3> sosDisplacement(const glm::dvec3& dir) {
  const glm::dvec3 g(0.5772156649015329, 0.6180339887498949, 0.5345224838248488);
  glm::dvec3 v1 = glm::cross(dir, g);
  if (glm::dot(v1, v1) < 1e-12) v1 = glm::cross(dir, glm::dvec3(g.z, -g.x, g.y));
  return {v1, glm::cross(dir, v1)};
}

/// Rays per mesh class for the adversarial suites: TET_ADVERSARIAL_RAYS, default 100000.
inline size_t adversarialRayCount() {
  const char* env = std::getenv("TET_ADVERSARIAL_RAYS");
  if (!env || !*env) return 100000;
  char* end = nullptr;
  const unsigned long long n = std::strtoull(env, &end, 10);
  return end && *end == '\0' && n > 0 ? size_t(n) : 100000;
}

}  // namespace tet::testing
