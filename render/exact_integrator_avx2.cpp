// SPDX-License-Identifier: AGPL-3.0-or-later
// ExactIntegrator's batch body (render/exact_kernel.h) compiled for AVX2: four lanes a
// register. Built with -mavx2 (render/CMakeLists.txt) and called only where the CPU has it
// (ExactIntegrator::batchIsaSupported).
#include "render/exact_kernel.h"

namespace tet::exact_batch {

uint32_t avx2(const ExactIntegrator::Tables& t, const Segment* seg, ExactCursor* cursor,
              SegmentRadiance* out) {
  return batchBody(t, seg, cursor, out);
}

}  // namespace tet::exact_batch
