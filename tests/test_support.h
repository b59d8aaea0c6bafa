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
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mesh/bounds.h"
#include "mesh/tet_mesh.h"
#include "render/image.h"
#include "render/ray.h"
#include "render/segment.h"

namespace tet::testing {

/// The message of the std::runtime_error `f` throws (a reader's one-line error), or "" when
/// it throws none; any other exception fails the test as it propagates.
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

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

/// The rounding bound of the walk's accuracy contract (README "The walk's accuracy
/// contract", C3) for tet `tet` on `ray`: 16·ε·(R + L)/max(g, 10⁻³), ε the unit roundoff
/// of double, R the radius of the mesh's box, L the ray's length through the mesh, g the
/// smallest |n̂·d| of the tet's faces (moving a vertex by δ moves where the ray meets a face
/// by δ/|n̂·d|: any floating-point method's t is that well conditioned, no better).
inline double contractBound(const TetMesh& mesh, const Ray& ray, uint32_t tet, double chord) {
  const auto p = mesh.tetPoints(tet);
  double graze = 1.0;
  for (int i = 0; i < 4; ++i) {
    const glm::dvec3& a = p[(i + 1) % 4];
    const glm::dvec3 n = glm::cross(p[(i + 2) % 4] - a, p[(i + 3) % 4] - a);
    const double len = glm::length(n);
    if (len > 0.0) graze = std::min(graze, std::abs(glm::dot(n, ray.dir)) / len);
  }
  return 16.0 * 0x1p-53 * (0.5 * mesh.bounds().diagonal() + chord) / std::max(graze, 1e-3);
}

/// One ray's segments from the walk (`got`, in the order produced) against a reference
/// backend's (`ref`, any order), by the contract: C2 — front to back, never overlapping, no
/// tet twice; C3 — a tet both report starts and ends within contractBound() of the
/// reference's; a tet only one reports is shorter than that (a rounding decision at an
/// edge or vertex).
inline ::testing::AssertionResult withinContract(const std::vector<Segment>& got,
                                                 std::vector<Segment> ref, const TetMesh& mesh,
                                                 const Ray& ray) {
  double chord = 0.0;
  for (const Segment& s : ref) chord += s.length();
  const auto tol = [&](uint32_t tet) { return contractBound(mesh, ray, tet, chord); };
  for (size_t i = 0; i < got.size(); ++i) {
    if (!(got[i].tExit >= got[i].tEnter))
      return ::testing::AssertionFailure() << "segment " << i << " of tet " << got[i].tet
                                           << " ends before it starts";
    if (i > 0 && got[i].tEnter < got[i - 1].tExit)
      return ::testing::AssertionFailure()
             << "segment " << i << " of tet " << got[i].tet << " starts at " << got[i].tEnter
             << " before the previous one ends at " << got[i - 1].tExit;
  }
  std::map<uint32_t, const Segment*> mine;
  for (const Segment& s : got)
    if (!mine.emplace(s.tet, &s).second)
      return ::testing::AssertionFailure() << "tet " << s.tet << " crossed twice";
  std::map<uint32_t, const Segment*> theirs;
  for (const Segment& s : ref) theirs.emplace(s.tet, &s);
  for (const auto& [tet, s] : mine) {
    const auto it = theirs.find(tet);
    if (it == theirs.end()) {
      if (s->length() > tol(tet))
        return ::testing::AssertionFailure() << "tet " << tet << " crossed for " << s->length()
                                             << " (tolerance " << tol(tet)
                                             << "), not in the reference";
      continue;
    }
    const Segment& r = *it->second;
    if (std::abs(s->tEnter - r.tEnter) > tol(tet) || std::abs(s->tExit - r.tExit) > tol(tet))
      return ::testing::AssertionFailure()
             << "tet " << tet << " crossed over [" << s->tEnter << ", " << s->tExit
             << "], the reference [" << r.tEnter << ", " << r.tExit << "] (tolerance " << tol(tet)
             << ")";
  }
  for (const auto& [tet, r] : theirs)
    if (!mine.count(tet) && r->length() > tol(tet))
      return ::testing::AssertionFailure() << "reference tet " << tet << " crossed for "
                                           << r->length() << " (tolerance " << tol(tet)
                                           << ") missed";
  return ::testing::AssertionSuccess();
}

/// The image part of the contract (C4): every channel within `maxAbs` and the RMSE over all
/// channels within `rmse` of the reference image.
/// `ordered` with its tets and its vertices in a random order (seeded): the same mesh, as an
/// incoherent input would number it.
inline TetMesh shuffledMesh(const TetMesh& ordered, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<uint32_t> vperm(ordered.vertexCount()), tperm(ordered.tetCount());
  std::iota(vperm.begin(), vperm.end(), 0u);
  std::iota(tperm.begin(), tperm.end(), 0u);
  std::shuffle(vperm.begin(), vperm.end(), rng);
  std::shuffle(tperm.begin(), tperm.end(), rng);
  std::vector<glm::dvec3> points(vperm.size());
  std::vector<double> scalars(vperm.size());
  for (size_t v = 0; v < vperm.size(); ++v) {
    points[vperm[v]] = ordered.positions()[v];
    scalars[vperm[v]] = ordered.scalars()[v];
  }
  std::vector<Tet> tets(tperm.size());
  for (size_t t = 0; t < tperm.size(); ++t) {
    const Tet& o = ordered.tets()[tperm[t]];
    tets[t] = {vperm[o[0]], vperm[o[1]], vperm[o[2]], vperm[o[3]]};
  }
  return TetMesh(std::move(points), std::move(tets), std::move(scalars));
}

inline ::testing::AssertionResult imagesWithin(const Image& got, const Image& ref, double maxAbs,
                                               double rmse) {
  if (got.rgba.size() != ref.rgba.size()) return ::testing::AssertionFailure() << "sizes differ";
  double worst = 0.0, sum = 0.0;
  size_t at = 0;
  for (size_t i = 0; i < got.rgba.size(); ++i) {
    const double d = std::abs(double(got.rgba[i]) - double(ref.rgba[i]));
    if (!(d <= worst)) worst = d, at = i;
    sum += d * d;
  }
  const double r = got.rgba.empty() ? 0.0 : std::sqrt(sum / double(got.rgba.size()));
  if (!(worst <= maxAbs) || !(r <= rmse))
    return ::testing::AssertionFailure() << "max |difference| " << worst << " at value " << at
                                         << " (bound " << maxAbs << "), RMSE " << r << " (bound "
                                         << rmse << ")";
  return ::testing::AssertionSuccess();
}

}  // namespace tet::testing
