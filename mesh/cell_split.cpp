// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/cell_split.h"

#include <algorithm>
#include <span>

namespace tet {
namespace {

// A cell face as local vertex numbers; a triangle repeats nothing and has size 3.
struct Face {
  int size;
  int corner[4];
};

constexpr Face kHexFaces[] = {
    {4, {0, 3, 2, 1}}, {4, {4, 5, 6, 7}}, {4, {0, 1, 5, 4}},
    {4, {1, 2, 6, 5}}, {4, {2, 3, 7, 6}}, {4, {3, 0, 4, 7}},
};
constexpr Face kWedgeFaces[] = {
    {3, {0, 1, 2, 0}}, {3, {3, 5, 4, 0}}, {4, {0, 3, 4, 1}}, {4, {1, 4, 5, 2}}, {4, {2, 5, 3, 0}},
};
constexpr Face kPyramidFaces[] = {
    {4, {0, 3, 2, 1}}, {3, {0, 1, 4, 0}}, {3, {1, 2, 4, 0}}, {3, {2, 3, 4, 0}}, {3, {3, 0, 4, 0}},
};

// The cone from the cell's smallest global vertex over the faces that do not hold it;
// quadrilaterals are cut by the diagonal through their own smallest global vertex.
void coneSplit(std::span<const uint32_t> v, std::span<const Face> faces, std::vector<Tet>& out) {
  const int apex = int(std::min_element(v.begin(), v.end()) - v.begin());
  for (const Face& f : faces) {
    const bool holdsApex = std::any_of(f.corner, f.corner + f.size, [&](int c) {
      return c == apex || v[c] == v[apex];  // a collapsed cell may repeat the apex
    });
    if (holdsApex) continue;
    const uint32_t g = v[apex];
    if (f.size == 3) {
      out.push_back({g, v[f.corner[0]], v[f.corner[1]], v[f.corner[2]]});
      continue;
    }
    int first = 0;
    for (int k = 1; k < 4; ++k)
      if (v[f.corner[k]] < v[f.corner[first]]) first = k;
    const uint32_t a = v[f.corner[first]], b = v[f.corner[(first + 1) % 4]],
                   c = v[f.corner[(first + 2) % 4]], d = v[f.corner[(first + 3) % 4]];
    out.push_back({g, a, b, c});
    out.push_back({g, a, c, d});
  }
}

}  // namespace

void splitHexahedron(const std::array<uint32_t, 8>& v, std::vector<Tet>& out) {
  coneSplit(v, kHexFaces, out);
}

void splitWedge(const std::array<uint32_t, 6>& v, std::vector<Tet>& out) {
  coneSplit(v, kWedgeFaces, out);
}

void splitPyramid(const std::array<uint32_t, 5>& v, std::vector<Tet>& out) {
  coneSplit(v, kPyramidFaces, out);
}

}  // namespace tet
