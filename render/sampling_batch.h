// SPDX-License-Identifier: AGPL-3.0-or-later
// `samples` with one sample per crossing (SamplingIntegrator, N = 1) for eight crossings in
// AVX-512 or AVX2 lanes: what the walk's packets (render/walk_packet.h) integrate that
// setting with. Internal to render/walk_source.cpp and render/sampling_batch_avx512.cpp,
// render/sampling_batch_avx2.cpp; plain data only, for the reason walk_packet.h gives.
#pragma once

#include <cstddef>
#include <cstdint>

#include "render/exact_integrator.h"

namespace tet::sampling_batch {

/// The transfer function's knots as the kernel reads them, by field: rows of `stride`
/// doubles (the knot count rounded up to a multiple of 16, zero padded), so that with at
/// most 16 knots a field of every lane's knot is one two-register permute, not a gather.
struct Knots {
  enum Row { kOpacityS, kAlpha, kColorS, kRed, kGreen, kBlue, kRows };
  const double* rows = nullptr;  ///< kRows rows
  uint32_t stride = 0;
  uint32_t opacityCount = 0, colorCount = 0;
  double invUnit = 1.0;
  const double* row(Row r) const { return rows + size_t(r) * stride; }
};

/// For the lanes set in `lanes`: lane i's crossing (in.tEnter[i] … in.sExit[i]) integrated
/// as SamplingIntegrator::integrate(seg, cursor) does with N = 1, bit for bit, with lane i's
/// cursor at cursors[2i] (colour knot segment) and cursors[2i + 1] (opacity), into out's lane
/// i. Only lookups inside their cursor's knot segment are taken here, so the cursors do not
/// change; returns the lanes left for the scalar call (a lookup elsewhere, a scalar that is
/// not finite). Needs an AVX-512 CPU (walk_packet::supported()).
uint32_t avx512(const Knots& knots, const ExactIntegrator::BatchLanes& in, uint32_t lanes,
                const uint32_t* cursors, ExactIntegrator::BatchResult& out);
/// The same, bit for bit, by AVX2 (walk_packet::supportedAvx2()); the lanes not in `lanes`
/// give {0, 0, 0, 1} here too.
uint32_t avx2(const Knots& knots, const ExactIntegrator::BatchLanes& in, uint32_t lanes,
              const uint32_t* cursors, ExactIntegrator::BatchResult& out);

}  // namespace tet::sampling_batch
