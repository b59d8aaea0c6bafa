// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh/fresh_memory.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>

namespace tet {

void faultInParallel(void* data, size_t bytes) {
  constexpr size_t kPage = 4096, kChunk = size_t(2) << 20;
  if (bytes < 2 * kChunk) return;  // not worth a task: the filling thread takes them
  auto* const bytePtr = static_cast<volatile unsigned char*>(data);
  tbb::parallel_for(size_t(0), (bytes + kChunk - 1) / kChunk, [&](size_t c) {
    const size_t end = std::min(bytes, (c + 1) * kChunk);
    for (size_t at = c * kChunk; at < end; at += kPage) bytePtr[at] = 0;
  });
}

}  // namespace tet
