// SPDX-License-Identifier: AGPL-3.0-or-later
// Four-lane helpers of the AVX2 batches (render/exact_integrator_avx2.cpp,
// render/sampling_batch_avx2.cpp): lane masks of four 32-bit integers and of four doubles.
// Internal to units built with -mavx2, with internal linkage (an anonymous namespace), for
// the reason render/exact_kernel.h gives.
#pragma once

#include <immintrin.h>

#include <cstdint>

namespace tet {
namespace {
namespace avx2_lanes {

/// Four 32-bit lane masks as four 64-bit ones, over doubles.
inline __m256d widen(__m128i m) { return _mm256_castsi256_pd(_mm256_cvtepi32_epi64(m)); }
/// The lanes set in a mask over doubles, as bits 0–3.
inline uint32_t bits(__m256d m) { return uint32_t(_mm256_movemask_pd(m)); }
/// Unsigned a < b, lane by lane.
inline __m128i ltu(__m128i a, __m128i b) {
  const __m128i top = _mm_set1_epi32(int(0x80000000u));
  return _mm_cmpgt_epi32(_mm_xor_si128(b, top), _mm_xor_si128(a, top));
}

}  // namespace avx2_lanes
}  // namespace
}  // namespace tet
