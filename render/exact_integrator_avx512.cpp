// SPDX-License-Identifier: AGPL-3.0-or-later
// ExactIntegrator's batch kernel for AVX-512: all eight lanes in one register. Built with
// -mavx512f -mavx512dq -mavx512vl (render/CMakeLists.txt) and called only where the CPU has
// them (ExactIntegrator::batchIsaSupported). The arithmetic is the shared lane loops of
// exact_kernel.h (computeLanes, vectorised by the compiler); the gather is written out here,
// because the portable one is a scalar loop over the lanes that costs more than the series:
// the segments' fields come in by loads and a transpose, and the interval fields, for a transfer function
// of at most 16 intervals (the usual case), by one two-register permute each instead of a
// memory gather.
#include <immintrin.h>

#include <cstddef>

#include "render/exact_kernel.h"

namespace tet::exact_batch {

static_assert(sizeof(Segment) == 40 && offsetof(Segment, tEnter) == 8 &&
                  offsetof(Segment, tExit) == 16 && offsetof(Segment, sEnter) == 24 &&
                  offsetof(Segment, sExit) == 32,
              "the segment loads below assume this layout");
static_assert(sizeof(ExactCursor) == 4, "eight cursors are one 256-bit load");

namespace {

// The batch from the lanes' entry and exit, in registers: the cursors' intervals, the hit,
// two-piece and empty lanes (as gatherLanes() in exact_kernel.h decides them), the inputs
// of the shared lane loops, their colours and transmittances into the four arrays. Moves
// the two-piece lanes' cursors; returns the lanes for the scalar path.
[[gnu::always_inline]] inline uint32_t lanesFrom(const ExactIntegrator::Tables& t,
                                                 __m512d tEnter, __m512d tExit, __m512d sa,
                                                 __m512d sb, ExactCursor* cursor, double* red,
                                                 double* green, double* blue,
                                                 double* transmittance) {
  const __m512d zero = _mm512_setzero_pd();
  const __mmask8 all = 0xff;
  auto gather = [&](__m256i index, const double* base) {
    return _mm512_mask_i32gather_pd(zero, all, index, base, 8);
  };
  const __m256i k = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(cursor));
  const __m256i count = _mm256_set1_epi32(int(t.count));
  const __mmask8 known = _mm256_cmplt_epu32_mask(k, count);
  const __m256i k0 = _mm256_maskz_mov_epi32(known, k);  // unknown lanes read interval 0
  // Field f of each lane's interval `index`.
  const bool fewIntervals = t.count <= 16;
  auto field = [&](int f, __m256i index) {
    const double* row = t.fields + size_t(f) * t.stride;
    if (fewIntervals) {
      // Rows are zero padded to a multiple of 8: with at most 8 intervals the upper half is
      // never selected, but it must be readable.
      const __m512d low = _mm512_loadu_pd(row);
      const __m512d high = t.stride > 8 ? _mm512_loadu_pd(row + 8) : low;
      return _mm512_permutex2var_pd(low, _mm512_maskz_cvtepu32_epi64(all, index), high);
    }
    return gather(index, row);
  };
  const __m512d lo = field(0, k0), hi = field(1, k0), s0 = field(2, k0);

  const __m512d length = _mm512_sub_pd(tExit, tEnter);
  const __mmask8 positive = _mm512_cmp_pd_mask(length, zero, _CMP_GT_OQ);
  // x − x is 0 for a finite x, NaN for an infinite or NaN one.
  const __mmask8 finite = _mm512_cmp_pd_mask(_mm512_sub_pd(sa, sa), zero, _CMP_EQ_OQ) &
                          _mm512_cmp_pd_mask(_mm512_sub_pd(sb, sb), zero, _CMP_EQ_OQ);
  const __mmask8 empty = __mmask8(~(positive & finite));
  const __mmask8 inside = known & positive & _mm512_cmp_pd_mask(lo, sa, _CMP_LT_OQ) &
                          _mm512_cmp_pd_mask(sa, hi, _CMP_LT_OQ);
  const __mmask8 hit = inside & _mm512_cmp_pd_mask(lo, sb, _CMP_LE_OQ) &
                       _mm512_cmp_pd_mask(sb, hi, _CMP_LE_OQ);
  __mmask8 scalar = __mmask8(~(hit | empty));

  LaneInputs first, second;
  auto interval = [&](LaneInputs& lanes, __m256i index) {
    _mm512_store_pd(lanes.sigma0, field(3, index));
    _mm512_store_pd(lanes.sigmaSlope, field(4, index));
    for (int c = 0; c < 3; ++c) {
      _mm512_store_pd(lanes.color0[c], field(5 + c, index));
      _mm512_store_pd(lanes.slope[c], field(8 + c, index));
    }
  };
  interval(first, k0);
  __m512d db = _mm512_maskz_sub_pd(hit, sb, s0);
  __m512d len = _mm512_maskz_mov_pd(hit, length);
  __mmask8 two = 0;
  if (scalar & inside & finite) {
    // Lanes whose exit lies in the next interval the way the scalar goes: two pieces, cut
    // at the knot between them (forEachPiece's cut, its operations).
    const __mmask8 up = _mm512_cmp_pd_mask(sb, hi, _CMP_GT_OQ);
    const __m256i one = _mm256_set1_epi32(1);
    const __m256i k2 = _mm256_mask_add_epi32(_mm256_sub_epi32(k0, one), up, k0, one);
    const __mmask8 nextKnown = (up & _mm256_cmplt_epu32_mask(_mm256_add_epi32(k0, one), count)) |
                               (__mmask8(~up) & _mm256_cmpge_epu32_mask(k0, one));
    const __mmask8 maybeTwo = scalar & inside & finite & nextKnown;
    const __m256i next = _mm256_maskz_mov_epi32(maybeTwo, k2);
    const __m512d lo2 = field(0, next), hi2 = field(1, next), s02 = field(2, next);
    two = maybeTwo & ((up & _mm512_cmp_pd_mask(sb, hi2, _CMP_LE_OQ)) |
                      (__mmask8(~up) & _mm512_cmp_pd_mask(sb, lo2, _CMP_GE_OQ)));
    scalar &= __mmask8(~two);
    _mm256_mask_storeu_epi32(cursor, two, k2);
    const __m512d knot = _mm512_mask_blend_pd(up, lo, hi);
    const __m512d tKnot = _mm512_mul_pd(_mm512_sub_pd(knot, sa),
                                        _mm512_div_pd(length, _mm512_sub_pd(sb, sa)));
    db = _mm512_mask_sub_pd(db, two, knot, s0);
    len = _mm512_mask_mov_pd(len, two, tKnot);
    _mm512_store_pd(second.da, _mm512_maskz_sub_pd(two, knot, s02));
    _mm512_store_pd(second.db, _mm512_maskz_sub_pd(two, sb, s02));
    _mm512_store_pd(second.len, _mm512_maskz_sub_pd(two, length, tKnot));
    interval(second, next);
  }
  _mm512_store_pd(first.da, _mm512_maskz_sub_pd(hit | two, sa, s0));
  _mm512_store_pd(first.db, db);
  _mm512_store_pd(first.len, len);
  return uint32_t(scalar) |
         computePieces(first, second, two, red, green, blue, transmittance);
}

}  // namespace

uint32_t avx512(const ExactIntegrator::Tables& t, const Segment* seg, ExactCursor* cursor,
                SegmentRadiance* out) {
  // A segment's tEnter, tExit, sEnter, sExit are four consecutive doubles: one 256-bit load
  // each, then a 4×8 transpose in registers. (Four 8-lane gathers did the same and cost
  // twice the rest of the batch on an AMD EPYC: walk_bench mode 3, 16.5 ns a crossing
  // against 5.5 for the lane form, whose fields come in by plain loads.)
  auto row = [&](int i) { return _mm256_loadu_pd(&seg[i].tEnter); };
  // Zero-masked forms throughout: the plain ones start from an undefined register (GCC 12's
  // bug 105593, as below).
  const __mmask8 all = 0xff;
  auto join = [&](int lo, int hi) {
    const __m512d low = _mm512_maskz_insertf64x4(all, _mm512_setzero_pd(), row(lo), 0);
    return _mm512_maskz_insertf64x4(all, low, row(hi), 1);
  };
  const __m512d z0 = join(0, 4), z1 = join(1, 5), z2 = join(2, 6), z3 = join(3, 7);
  // Per 256-bit half: (tEnter, tExit, sEnter, sExit) of segments i, j interleaved in pairs.
  const __m512d enter01 = _mm512_maskz_unpacklo_pd(all, z0, z1);
  const __m512d exit01 = _mm512_maskz_unpackhi_pd(all, z0, z1);
  const __m512d enter23 = _mm512_maskz_unpacklo_pd(all, z2, z3);
  const __m512d exit23 = _mm512_maskz_unpackhi_pd(all, z2, z3);
  const __m512i tPart = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
  const __m512i sPart = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
  const __m512d tEnter = _mm512_permutex2var_pd(enter01, tPart, enter23);
  const __m512d sa = _mm512_permutex2var_pd(enter01, sPart, enter23);
  const __m512d tExit = _mm512_permutex2var_pd(exit01, tPart, exit23);
  const __m512d sb = _mm512_permutex2var_pd(exit01, sPart, exit23);

  alignas(64) double red[8], green[8], blue[8], transmittance[8];
  const uint32_t scalar = lanesFrom(t, tEnter, tExit, sa, sb, cursor, red, green, blue, transmittance);
  for (int i = 0; i < 8; ++i) {
    out[i].color.r = red[i];
    out[i].color.g = green[i];
    out[i].color.b = blue[i];
    out[i].transmittance = transmittance[i];
  }
  return scalar;
}

uint32_t avx512(const ExactIntegrator::Tables& t, const ExactIntegrator::BatchLanes& in,
                ExactCursor* cursor, ExactIntegrator::BatchResult& out) {
  return lanesFrom(t, _mm512_load_pd(in.tEnter), _mm512_load_pd(in.tExit),
                   _mm512_load_pd(in.sEnter), _mm512_load_pd(in.sExit), cursor, out.red,
                   out.green, out.blue, out.transmittance);
}

}  // namespace tet::exact_batch
