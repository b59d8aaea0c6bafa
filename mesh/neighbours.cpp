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
};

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
  m_codes.resize(n);  // every face is written by the pairing below

  // Counting sort of the 4n faces by their smallest vertex: offsets[v] .. offsets[v+1] is
  // the bucket of faces whose smallest vertex is v. Two atomic increments per tet.
  std::vector<uint32_t> cursor(vertexCount + 1, 0);
  const auto tetRange = tbb::blocked_range<size_t>(0, n, 1 << 14);
  std::atomic<bool> outOfRange = false;
  tbb::parallel_for(tetRange, [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const Tet& v = tets[t];
      if (std::max(std::max(v[0], v[1]), std::max(v[2], v[3])) >= vertexCount) {
        outOfRange.store(true, std::memory_order_relaxed);
        continue;
      }
      const MinVertices m = minVertices(v);
      std::atomic_ref<uint32_t>(cursor[m.lowest]).fetch_add(3, std::memory_order_relaxed);
      std::atomic_ref<uint32_t>(cursor[m.second]).fetch_add(1, std::memory_order_relaxed);
    }
  });
  if (outOfRange) throwOutOfRange();
  std::vector<uint64_t> offsets(vertexCount + 1, 0);
  for (size_t v = 0; v < vertexCount; ++v) {
    offsets[v + 1] = offsets[v] + cursor[v];
    cursor[v] = 0;
  }
  // Not zero-filled: every slot is written once below (pages are touched in parallel).
  const std::unique_ptr<uint32_t[]> bucket(new uint32_t[4 * n]);
  tbb::parallel_for(tetRange, [&](const tbb::blocked_range<size_t>& r) {
    for (size_t t = r.begin(); t != r.end(); ++t) {
      const Tet& v = tets[t];
      const MinVertices m = minVertices(v);
      uint64_t slot =
          offsets[m.lowest] +
          std::atomic_ref<uint32_t>(cursor[m.lowest]).fetch_add(3, std::memory_order_relaxed);
      for (int k = 0; k < 4; ++k)
        if (k != m.lowestSlot) bucket[slot++] = uint32_t(4 * t + k);
      slot = offsets[m.second] +
             std::atomic_ref<uint32_t>(cursor[m.second]).fetch_add(1, std::memory_order_relaxed);
      bucket[slot] = uint32_t(4 * t + m.lowestSlot);
    }
  });

  // Pair equal faces inside each bucket. Sorting by (face, code) makes the pairing and the
  // non-manifold list independent of the order the parallel fill produced.
  tbb::enumerable_thread_specific<BucketCounts> perThread;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, vertexCount, 1 << 12),
      [&](const tbb::blocked_range<size_t>& r) {
        BucketCounts& acc = perThread.local();
        auto& scratch = acc.scratch;
        for (size_t v = r.begin(); v != r.end(); ++v) {
          const uint64_t begin = offsets[v], end = offsets[v + 1];
          if (begin == end) continue;
          scratch.clear();
          for (uint64_t i = begin; i < end; ++i) {
            const uint32_t c = bucket[i];
            const FaceVertices f = sortedFace(tets[c >> 2], int(c & 3u));
            scratch.emplace_back((uint64_t(f[1]) << 32) | f[2], c);
          }
          std::sort(scratch.begin(), scratch.end());
          for (size_t i = 0; i < scratch.size();) {
            size_t j = i + 1;
            while (j < scratch.size() && scratch[j].first == scratch[i].first) ++j;
            const size_t run = j - i;
            if (run == 1) {
              const uint32_t a = scratch[i].second;
              m_codes[a >> 2][a & 3u] = kBoundary;
              ++acc.boundary;
            } else if (run == 2) {
              const uint32_t a = scratch[i].second, b = scratch[i + 1].second;
              m_codes[a >> 2][a & 3u] = b;
              m_codes[b >> 2][b & 3u] = a;
              ++acc.interior;
            } else {
              const uint64_t key = scratch[i].first;
              acc.nonManifold.push_back({{uint32_t(v), uint32_t(key >> 32), uint32_t(key)},
                                         uint32_t(run),
                                         scratch[i].second >> 2});
              for (size_t k = i; k < j; ++k) {
                const uint32_t c = scratch[k].second;
                m_codes[c >> 2][c & 3u] = kNonManifold;
              }
            }
            i = j;
          }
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
