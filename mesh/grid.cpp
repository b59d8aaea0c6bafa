// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/grid.h"

#include <sstream>
#include <stdexcept>

namespace tet {
namespace {

// Local corner label xyz (each digit 0 or 1) as an offset bit pattern: bit 0 = x.
constexpr int corner(int x, int y, int z) { return x | (y << 1) | (z << 2); }

// The seed paper's five tets (section 2.1): {000,001,011,101}, {000,011,010,110},
// {000,100,110,101}, {000,110,011,101}, {111,101,110,011}; labels read as xyz.
constexpr int kPaper5[5][4] = {
    {corner(0, 0, 0), corner(0, 0, 1), corner(0, 1, 1), corner(1, 0, 1)},
    {corner(0, 0, 0), corner(0, 1, 1), corner(0, 1, 0), corner(1, 1, 0)},
    {corner(0, 0, 0), corner(1, 0, 0), corner(1, 1, 0), corner(1, 0, 1)},
    {corner(0, 0, 0), corner(1, 1, 0), corner(0, 1, 1), corner(1, 0, 1)},
    {corner(1, 1, 1), corner(1, 0, 1), corner(1, 1, 0), corner(0, 1, 1)},
};

// Kuhn's six tets: one monotone path 000 → 111 per permutation of the axes.
constexpr int kKuhn6[6][4] = {
    {corner(0, 0, 0), corner(1, 0, 0), corner(1, 1, 0), corner(1, 1, 1)},
    {corner(0, 0, 0), corner(1, 0, 0), corner(1, 0, 1), corner(1, 1, 1)},
    {corner(0, 0, 0), corner(0, 1, 0), corner(1, 1, 0), corner(1, 1, 1)},
    {corner(0, 0, 0), corner(0, 1, 0), corner(0, 1, 1), corner(1, 1, 1)},
    {corner(0, 0, 0), corner(0, 0, 1), corner(1, 0, 1), corner(1, 1, 1)},
    {corner(0, 0, 0), corner(0, 0, 1), corner(0, 1, 1), corner(1, 1, 1)},
};

}  // namespace

int tetsPerCell(GridSplit split) { return split == GridSplit::kKuhn6 ? 6 : 5; }

std::vector<Tet> splitGrid(const GridDims& dims, GridSplit split) {
  if (dims.pointCount() > uint64_t(UINT32_MAX)) {
    std::ostringstream msg;
    msg << "grid " << dims.nx << "x" << dims.ny << "x" << dims.nz << " has more than 2^32 points";
    throw std::invalid_argument(msg.str());
  }
  std::vector<Tet> tets;
  tets.reserve(dims.cellCount() * tetsPerCell(split));
  if (dims.cellCount() == 0) return tets;
  for (uint32_t k = 0; k + 1 < dims.nz; ++k) {
    for (uint32_t j = 0; j + 1 < dims.ny; ++j) {
      for (uint32_t i = 0; i + 1 < dims.nx; ++i) {
        // alt5 mirrors odd cells (x → 1−x) so that neighbouring cells pick the same face
        // diagonal (docs/conventions.md §2); paper5 does not, and so does not conform.
        const bool mirror = split == GridSplit::kAlt5 && ((i + j + k) & 1u);
        auto vertex = [&](int c) {
          const uint32_t x = (c & 1) ^ (mirror ? 1 : 0);
          return dims.index(i + x, j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        };
        if (split == GridSplit::kKuhn6) {
          for (const auto& t : kKuhn6)
            tets.push_back({vertex(t[0]), vertex(t[1]), vertex(t[2]), vertex(t[3])});
        } else {
          for (const auto& t : kPaper5)
            tets.push_back({vertex(t[0]), vertex(t[1]), vertex(t[2]), vertex(t[3])});
        }
      }
    }
  }
  return tets;
}

std::vector<glm::dvec3> regularGridPoints(const GridDims& dims, const glm::dvec3& origin,
                                          const glm::dvec3& spacing) {
  std::vector<glm::dvec3> points;
  points.reserve(dims.pointCount());
  for (uint32_t k = 0; k < dims.nz; ++k)
    for (uint32_t j = 0; j < dims.ny; ++j)
      for (uint32_t i = 0; i < dims.nx; ++i)
        points.push_back(origin + glm::dvec3(i, j, k) * spacing);
  return points;
}

TetMesh gridToTetMesh(const GridDims& dims, std::vector<glm::dvec3> points,
                      std::vector<double> scalars, GridSplit split, std::string scalarName) {
  if (points.size() != dims.pointCount()) {
    std::ostringstream msg;
    msg << "grid " << dims.nx << "x" << dims.ny << "x" << dims.nz << " needs " << dims.pointCount()
        << " points, got " << points.size();
    throw std::invalid_argument(msg.str());
  }
  return TetMesh(std::move(points), gridTets(dims, split), std::move(scalars),
                 std::move(scalarName));
}

std::vector<Tet> gridTets(const GridDims& dims, GridSplit split) {
  auto tets = splitGrid(dims, split);
  // The split's vertex order is ours, not the file's: orient every tet positively in index
  // space (i,j,k), where the split's signs are fixed. A folded or left-handed curvilinear
  // grid still yields negative tets in world space, which TetMesh records as read.
  auto ijk = [&](uint32_t v) {
    return glm::dvec3(v % dims.nx, (v / dims.nx) % dims.ny, v / (uint64_t(dims.nx) * dims.ny));
  };
  for (Tet& t : tets)
    if (orient3d(ijk(t[0]), ijk(t[1]), ijk(t[2]), ijk(t[3])) < 0.0) std::swap(t[2], t[3]);
  return tets;
}

}  // namespace tet
