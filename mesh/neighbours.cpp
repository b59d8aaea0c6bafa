// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/neighbours.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "mesh/fresh_memory.h"

namespace tet {
namespace {

// The face's vertices, ascending.
FaceVertices sortedFace(const Tet& t, int face) {
  FaceVertices f = tetFace(t, face);
  if (f[0] > f[1]) std::swap(f[0], f[1]);
  if (f[1] > f[2]) std::swap(f[1], f[2]);
  if (f[0] > f[1]) std::swap(f[0], f[1]);
  return f;
}

// The smallest vertex of a tet is the smallest vertex of the three faces that hold it; the
// fourth face, opposite it, has the second smallest (equal if the tet repeats a vertex).
struct MinVertices {
  uint32_t lowest, second;
  int lowestSlot;
};
MinVertices minVertices(const Tet& v) {
  int k = 0;
  for (int j = 1; j < 4; ++j)
    if (v[j] < v[k]) k = j;
  uint32_t second = 0xFFFFFFFFu;
  for (int j = 0; j < 4; ++j)
    if (j != k) second = std::min(second, v[j]);
  return {v[k], second, k};
}

struct BucketCounts {
  size_t boundary = 0;
  size_t interior = 0;
  std::vector<NonManifoldFace> nonManifold;
  // (other two vertices packed, face code), reused across buckets.
  std::vector<std::pair<uint64_t, uint32_t>> scratch;
  // The same packed in one word where the bucket allows (see packBucket()).
  std::vector<uint64_t> packed;
};

// Per block of tets, the buckets (smallest and second smallest vertices) its tets go to,
// and, where those vertices span a narrow range (a mesh whose tets are stored near their
// neighbours: nearly every mesh, and the walk's own reordered ones), how many of each: so
// that the block adds to each bucket's count, or reserves its slots, with one atomic
// operation per vertex it touches instead of two per tet.
constexpr size_t kTetBlock = size_t(1) << 13;
struct BlockScratch {
  std::vector<uint32_t> lowest, second;  // per tet of the block
  std::vector<uint32_t> local;           // per vertex of the block's range
};

// Gathers the block's vertices: kOutOfRange when a tet names a vertex >= vertexCount
// (nothing else done), kNarrow when they span a range narrow enough for `local` (then
// sized and zeroed, indexed by vertex − first), else kWide.
enum class Block { kOutOfRange, kNarrow, kWide };
Block gatherBlock(const std::vector<Tet>& tets, size_t vertexCount, size_t begin, size_t end,
                  BlockScratch& b, uint32_t& first) {
  b.lowest.resize(end - begin);
  b.second.resize(end - begin);
  uint32_t lo = 0xFFFFFFFFu, hi = 0, top = 0;
  for (size_t t = begin; t != end; ++t) {
    const Tet& v = tets[t];
    top = std::max(top, std::max(std::max(v[0], v[1]), std::max(v[2], v[3])));
    const MinVertices m = minVertices(v);
    b.lowest[t - begin] = m.lowest;
    b.second[t - begin] = m.second;
    lo = std::min(lo, m.lowest);
    hi = std::max(hi, m.second);
  }
  if (top >= vertexCount) return Block::kOutOfRange;
  first = lo;
  if (size_t(hi - lo) >= 8 * (end - begin)) return Block::kWide;
  b.local.assign(size_t(hi - lo) + 1, 0);
  return Block::kNarrow;
}

}  // namespace

FaceNeighbours::FaceNeighbours(const std::vector<Tet>& tets, size_t vertexCount) {
  if (tets.size() > kMaxTets) {
    std::ostringstream msg;
    msg << "face neighbours: " << tets.size() << " tets, at most " << kMaxTets << " supported";
    throw std::invalid_argument(msg.str());
  }
  auto throwOutOfRange = [&] {
    for (size_t i = 0; i < tets.size(); ++i) {
      for (int k = 0; k < 4; ++k) {
        if (tets[i][k] >= vertexCount) {
          std::ostringstream msg;
          msg << "face neighbours: tet " << i << " refers to vertex " << tets[i][k]
              << ", but there are " << vertexCount << " vertices";
          throw std::invalid_argument(msg.str());
        }
      }
    }
  };
  const size_t n = tets.size();
  if (n == 0) return;
  m_codes.resize(n);  // not zeroed: every face is written by the pairing below, in parallel

  // Counting sort by smallest vertex, two entries per tet: `2·t` in the bucket of its
  // smallest vertex stands for the three faces that hold it, `2·t + 1` in the bucket of
  // its second smallest for the face opposite the smallest (8 bytes a tet, not 16 for one
  // entry per face). offsets[v] .. offsets[v+1] is the bucket of vertex v.
  std::vector<uint32_t> cursor(vertexCount + 1, 0);
  const auto tetBlocks = tbb::blocked_range<size_t>(0, n, kTetBlock);
  const auto add = [&](uint32_t v, uint32_t count) {
    return std::atomic_ref<uint32_t>(cursor[v]).fetch_add(count, std::memory_order_relaxed);
  };
  std::atomic<bool> outOfRange = false;
  tbb::enumerable_thread_specific<BlockScratch> blockScratch;
  tbb::parallel_for(tetBlocks, [&](const tbb::blocked_range<size_t>& r) {
    BlockScratch& b = blockScratch.local();
    uint32_t first = 0;
    const size_t count = r.end() - r.begin();
    const Block kind = gatherBlock(tets, vertexCount, r.begin(), r.end(), b, first);
    if (kind == Block::kOutOfRange) {
      outOfRange.store(true, std::memory_order_relaxed);
      return;
    }
    if (kind == Block::kWide) {
      for (size_t i = 0; i < count; ++i) add(b.lowest[i], 1), add(b.second[i], 1);
      return;
    }
    for (size_t i = 0; i < count; ++i) ++b.local[b.lowest[i] - first], ++b.local[b.second[i] - first];
    for (size_t k = 0; k < b.local.size(); ++k)
      if (b.local[k]) add(uint32_t(first + k), b.local[k]);
  });
  if (outOfRange) throwOutOfRange();
  // 2n <= 2^31 entries (kMaxTets): 32-bit offsets.
  std::vector<uint32_t> offsets(vertexCount + 1, 0);
  for (size_t v = 0; v < vertexCount; ++v) {
    offsets[v + 1] = offsets[v] + cursor[v];
    cursor[v] = 0;
  }
  // Not zero-filled: every slot is written once below (pages are touched in parallel).
  const std::unique_ptr<uint32_t[]> bucket(new uint32_t[2 * n]);
  tbb::parallel_for(tetBlocks, [&](const tbb::blocked_range<size_t>& r) {
    BlockScratch& b = blockScratch.local();
    uint32_t first = 0;
    const size_t count = r.end() - r.begin();
    if (gatherBlock(tets, vertexCount, r.begin(), r.end(), b, first) != Block::kNarrow) {
      for (size_t i = 0; i < count; ++i) {
        const uint32_t t = uint32_t(r.begin() + i);
        bucket[offsets[b.lowest[i]] + add(b.lowest[i], 1)] = 2 * t;
        bucket[offsets[b.second[i]] + add(b.second[i], 1)] = 2 * t + 1;
      }
      return;
    }
    // Count, reserve each vertex's slots at once, then fill them in order.
    for (size_t i = 0; i < count; ++i) ++b.local[b.lowest[i] - first], ++b.local[b.second[i] - first];
    for (size_t k = 0; k < b.local.size(); ++k) {
      if (!b.local[k]) continue;
      const uint32_t v = uint32_t(first + k);
      b.local[k] = offsets[v] + add(v, b.local[k]);
    }
    for (size_t i = 0; i < count; ++i) {
      const uint32_t t = uint32_t(r.begin() + i);
      bucket[b.local[b.lowest[i] - first]++] = 2 * t;
      bucket[b.local[b.second[i] - first]++] = 2 * t + 1;
    }
  });
  std::vector<uint32_t>().swap(cursor);

  // Pair equal faces inside each bucket. Sorting by (face, code) makes the pairing and the
  // non-manifold list independent of the order the parallel fill produced.
  tbb::enumerable_thread_specific<BucketCounts> perThread;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, vertexCount, 1 << 12),
      [&](const tbb::blocked_range<size_t>& r) {
        BucketCounts& acc = perThread.local();
        auto& scratch = acc.scratch;
        for (size_t v = r.begin(); v != r.end(); ++v) {
          const uint32_t begin = offsets[v], end = offsets[v + 1];
          if (begin == end) continue;
          // Each face of the bucket once, as (its other two vertices, its code); `add`
          // returns false when the word cannot hold it.
          const auto gather = [&](auto&& add) {
            for (uint32_t i = begin; i < end; ++i) {
              const uint32_t t = bucket[i] >> 1;
              const Tet& tet = tets[t];
              const int lowestSlot = minVertices(tet).lowestSlot;
              if (bucket[i] & 1u) {
                if (!add(sortedFace(tet, lowestSlot), 4 * t + uint32_t(lowestSlot))) return false;
              } else {
                // The three faces that hold the lowest vertex v: the other two vertices of
                // the face opposite slot k are the tet's two slots that are neither k nor
                // v's, ascending (v is the least of all four), without sorting each face.
                int slot[3];
                for (int k = 0, m = 0; k < 4; ++k)
                  if (k != lowestSlot) slot[m++] = k;
                for (int m = 0; m < 3; ++m) {
                  const uint32_t p = tet[slot[(m + 1) % 3]], q = tet[slot[(m + 2) % 3]];
                  if (!add(FaceVertices{uint32_t(v), std::min(p, q), std::max(p, q)},
                           4 * t + uint32_t(slot[m])))
                    return false;
                }
              }
            }
            return true;
          };
          // Equal keys are one face: pair, mark boundary or report it. `key(i)` is the
          // other two vertices of entry i, `code(i)` its face code.
          const auto pairRuns = [&](size_t size, auto&& key, auto&& code) {
            for (size_t i = 0; i < size;) {
              size_t j = i + 1;
              while (j < size && key(j) == key(i)) ++j;
              const size_t run = j - i;
              if (run == 1) {
                const uint32_t a = code(i);
                m_codes[a >> 2][a & 3u] = kBoundary;
                ++acc.boundary;
              } else if (run == 2) {
                const uint32_t a = code(i), b = code(i + 1);
                m_codes[a >> 2][a & 3u] = b;
                m_codes[b >> 2][b & 3u] = a;
                ++acc.interior;
              } else {
                const std::pair<uint32_t, uint32_t> k = key(i);
                acc.nonManifold.push_back(
                    {{uint32_t(v), k.first, k.second}, uint32_t(run), code(i) >> 2});
                for (size_t m = i; m < j; ++m) {
                  const uint32_t c = code(m);
                  m_codes[c >> 2][c & 3u] = kNonManifold;
                }
              }
              i = j;
            }
          };
          // Most buckets: the other two vertices within 2^16 of v (a mesh stored with its
          // tets' vertices near each other), so (b − v, c − v, code) is one word to sort.
          auto& packed = acc.packed;
          packed.clear();
          const bool fits = gather([&](const FaceVertices& f, uint32_t code) {
            const uint64_t b = f[1] - uint32_t(v), c = f[2] - uint32_t(v);
            if ((b | c) >> 16) return false;
            packed.push_back(b << 48 | c << 32 | code);
            return true;
          });
          if (fits) {
            std::sort(packed.begin(), packed.end());
            pairRuns(
                packed.size(),
                [&](size_t i) {
                  return std::pair<uint32_t, uint32_t>(uint32_t(v + (packed[i] >> 48)),
                                                       uint32_t(v + ((packed[i] >> 32) & 0xFFFFu)));
                },
                [&](size_t i) { return uint32_t(packed[i]); });
            continue;
          }
          scratch.clear();
          gather([&](const FaceVertices& f, uint32_t code) {
            scratch.emplace_back((uint64_t(f[1]) << 32) | f[2], code);
            return true;
          });
          std::sort(scratch.begin(), scratch.end());
          pairRuns(
              scratch.size(),
              [&](size_t i) {
                return std::pair<uint32_t, uint32_t>(uint32_t(scratch[i].first >> 32),
                                                     uint32_t(scratch[i].first));
              },
              [&](size_t i) { return scratch[i].second; });
        }
      });
  for (BucketCounts& acc : perThread) {
    m_boundaryFaceCount += acc.boundary;
    m_interiorFaceCount += acc.interior;
    m_nonManifoldFaces.insert(m_nonManifoldFaces.end(), acc.nonManifold.begin(),
                              acc.nonManifold.end());
  }
  std::sort(
      m_nonManifoldFaces.begin(), m_nonManifoldFaces.end(),
      [](const NonManifoldFace& a, const NonManifoldFace& b) { return a.vertices < b.vertices; });
}

}  // namespace tet
