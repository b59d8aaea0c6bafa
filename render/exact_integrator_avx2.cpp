// SPDX-License-Identifier: AGPL-3.0-or-later
// ExactIntegrator's batch kernels compiled for AVX2: four lanes a register. Built with -mavx2
// (render/CMakeLists.txt) and called only where the CPU has it
// (ExactIntegrator::batchIsaSupported). The segment form is the shared body of
// exact_kernel.h; the lane form (what the walk's AVX2 packets call) decides its lanes'
// intervals and pieces in registers, as the AVX-512 kernel's lanesFrom() does
// (exact_integrator_avx512.cpp), half a batch at a time, the interval fields by permutes
// of their rows in registers (gathers past 16 intervals); the series are the shared lane
// loops.
#include <immintrin.h>

#include "render/avx2_lanes.h"

#include "render/exact_kernel.h"

namespace tet::exact_batch {

uint32_t avx2(const ExactIntegrator::Tables& t, const Segment* seg, ExactCursor* cursor,
              SegmentRadiance* out) {
  return batchBody(t, seg, cursor, out);
}

namespace {

using D = __m256d;
using I = __m128i;  // four 32-bit lanes

using avx2_lanes::bits, avx2_lanes::ltu, avx2_lanes::widen;
inline D maskzSub(D m, D a, D b) { return _mm256_and_pd(m, _mm256_sub_pd(a, b)); }

// Lanes h·4 … h·4 + 3 of the batch: what lanesFrom() decides for them, into `first` and
// `second` at those lanes. Returns the scalar lanes' and the two-piece lanes' bits (0–3).
struct Half {
  uint32_t scalar, two;
};
inline Half half(const ExactIntegrator::Tables& t, const ExactIntegrator::BatchLanes& in, int h,
                 ExactCursor* cursor, LaneInputs& first, LaneInputs& second) {
  const int o = 4 * h;
  const D zero = _mm256_setzero_pd();
  const D ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const D tEnter = _mm256_load_pd(in.tEnter + o), tExit = _mm256_load_pd(in.tExit + o);
  const D sa = _mm256_load_pd(in.sEnter + o), sb = _mm256_load_pd(in.sExit + o);
  const I k = _mm_loadu_si128(reinterpret_cast<const I*>(cursor + o));
  const I count = _mm_set1_epi32(int(t.count));
  const I knownI = ltu(k, count);
  const D known = widen(knownI);
  const I k0 = _mm_and_si128(knownI, k);  // unknown lanes read interval 0
  // Field f of each lane's interval `index`: for a transfer function of at most 16
  // intervals (the usual case), one to four in-register permutes of the field's row (four
  // doubles a register, the row zero padded to a multiple of 8), else a gather.
  const uint32_t tables = t.count <= 4 ? 1 : t.count <= 8 ? 2 : t.count <= 16 ? 4 : 0;
  struct Lookup {
    __m256i words;  // the 32-bit words of entry (index mod 4) of a four-double register
    D upper4, upper8;  // lanes whose index has bit 2, bit 3 set
  };
  auto lookup = [&](I index) {
    const __m256i k = _mm256_cvtepi32_epi64(_mm_and_si128(index, _mm_set1_epi32(3)));
    const __m256i low = _mm256_slli_epi64(k, 1);  // word 2k, then 2k + 1 above it
    const __m256i words = _mm256_add_epi64(_mm256_add_epi64(low, _mm256_slli_epi64(low, 32)),
                                           _mm256_set1_epi64x(int64_t(1) << 32));
    auto bit = [&](int b) {
      return widen(_mm_cmpeq_epi32(_mm_and_si128(index, _mm_set1_epi32(b)), _mm_set1_epi32(b)));
    };
    return Lookup{words, bit(4), bit(8)};
  };
  auto field = [&](int f, I index, const Lookup& at) {
    const double* row = t.fields + size_t(f) * t.stride;
    if (tables == 0) return _mm256_mask_i32gather_pd(zero, row, index, ones, 8);
    auto table = [&](int q) {
      return _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(
          _mm256_castpd_si256(_mm256_loadu_pd(row + 4 * q)), at.words));
    };
    const D first = tables == 1 ? table(0) : _mm256_blendv_pd(table(0), table(1), at.upper4);
    if (tables <= 2) return first;
    return _mm256_blendv_pd(first, _mm256_blendv_pd(table(2), table(3), at.upper4), at.upper8);
  };
  const Lookup atK0 = lookup(k0);
  const D lo = field(0, k0, atK0), hi = field(1, k0, atK0), s0 = field(2, k0, atK0);

  const D length = _mm256_sub_pd(tExit, tEnter);
  const D positive = _mm256_cmp_pd(length, zero, _CMP_GT_OQ);
  // x − x is 0 for a finite x, NaN for an infinite or NaN one.
  const D finite = _mm256_and_pd(_mm256_cmp_pd(_mm256_sub_pd(sa, sa), zero, _CMP_EQ_OQ),
                                 _mm256_cmp_pd(_mm256_sub_pd(sb, sb), zero, _CMP_EQ_OQ));
  const D empty = _mm256_andnot_pd(_mm256_and_pd(positive, finite), ones);
  const D inside = _mm256_and_pd(_mm256_and_pd(known, positive),
                                 _mm256_and_pd(_mm256_cmp_pd(lo, sa, _CMP_LT_OQ),
                                               _mm256_cmp_pd(sa, hi, _CMP_LT_OQ)));
  const D hit = _mm256_and_pd(inside, _mm256_and_pd(_mm256_cmp_pd(lo, sb, _CMP_LE_OQ),
                                                    _mm256_cmp_pd(sb, hi, _CMP_LE_OQ)));
  D scalar = _mm256_andnot_pd(_mm256_or_pd(hit, empty), ones);

  auto interval = [&](LaneInputs& lanes, I index, const Lookup& at) {
    _mm256_store_pd(lanes.sigma0 + o, field(3, index, at));
    _mm256_store_pd(lanes.sigmaSlope + o, field(4, index, at));
    for (int c = 0; c < 3; ++c) {
      _mm256_store_pd(lanes.color0[c] + o, field(5 + c, index, at));
      _mm256_store_pd(lanes.slope[c] + o, field(8 + c, index, at));
    }
  };
  interval(first, k0, atK0);
  D db = maskzSub(hit, sb, s0);
  D len = _mm256_and_pd(hit, length);
  D two = zero;
  // Lanes whose exit lies in the next interval the way the scalar goes: two pieces, cut at
  // the knot between them (forEachPiece's cut, its operations).
  const D up = _mm256_cmp_pd(sb, hi, _CMP_GT_OQ);
  const I upI = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(
      _mm256_castpd_si256(up), _mm256_setr_epi32(0, 2, 4, 6, 0, 0, 0, 0)));
  const I one = _mm_set1_epi32(1);
  const I k2 = _mm_blendv_epi8(_mm_sub_epi32(k0, one), _mm_add_epi32(k0, one), upI);
  const I nextKnownI = _mm_or_si128(_mm_and_si128(upI, ltu(_mm_add_epi32(k0, one), count)),
                                    _mm_andnot_si128(upI, ltu(_mm_setzero_si128(), k0)));
  const D maybeTwo = _mm256_and_pd(_mm256_and_pd(scalar, inside),
                                   _mm256_and_pd(finite, widen(nextKnownI)));
  const I maybeTwoI = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(
      _mm256_castpd_si256(maybeTwo), _mm256_setr_epi32(0, 2, 4, 6, 0, 0, 0, 0)));
  uint32_t twoBits = 0;
  if (bits(maybeTwo) != 0) {
    const I next = _mm_and_si128(maybeTwoI, k2);
    const Lookup atNext = lookup(next);
    const D lo2 = field(0, next, atNext), hi2 = field(1, next, atNext),
            s02 = field(2, next, atNext);
    two = _mm256_and_pd(maybeTwo,
                        _mm256_or_pd(_mm256_and_pd(up, _mm256_cmp_pd(sb, hi2, _CMP_LE_OQ)),
                                     _mm256_andnot_pd(up, _mm256_cmp_pd(sb, lo2, _CMP_GE_OQ))));
    scalar = _mm256_andnot_pd(two, scalar);
    twoBits = bits(two);
    alignas(16) uint32_t k2Lanes[4];
    _mm_store_si128(reinterpret_cast<I*>(k2Lanes), k2);
    for (uint32_t b = twoBits; b != 0; b &= b - 1) {
      const int i = __builtin_ctz(b);
      cursor[o + i].interval = k2Lanes[i];
    }
    const D knot = _mm256_blendv_pd(lo, hi, up);
    const D tKnot = _mm256_mul_pd(_mm256_sub_pd(knot, sa),
                                  _mm256_div_pd(length, _mm256_sub_pd(sb, sa)));
    db = _mm256_blendv_pd(db, _mm256_sub_pd(knot, s0), two);
    len = _mm256_blendv_pd(len, tKnot, two);
    _mm256_store_pd(second.da + o, maskzSub(two, knot, s02));
    _mm256_store_pd(second.db + o, maskzSub(two, sb, s02));
    _mm256_store_pd(second.len + o, maskzSub(two, length, tKnot));
    interval(second, next, atNext);
  } else {
    // No second piece in this half: empty lanes (read only if the other half has one).
    double* const rows[] = {second.da,        second.db,        second.len,
                            second.sigma0,    second.sigmaSlope, second.color0[0],
                            second.color0[1], second.color0[2], second.slope[0],
                            second.slope[1],  second.slope[2]};
    for (int r = 0; r < 11; ++r) _mm256_store_pd(rows[r] + o, zero);
  }
  _mm256_store_pd(first.da + o, maskzSub(_mm256_or_pd(hit, two), sa, s0));
  _mm256_store_pd(first.db + o, db);
  _mm256_store_pd(first.len + o, len);
  return {bits(scalar), twoBits};
}

}  // namespace

uint32_t avx2(const ExactIntegrator::Tables& t, const ExactIntegrator::BatchLanes& in,
              ExactCursor* cursor, ExactIntegrator::BatchResult& out) {
  LaneInputs first, second;
  const Half a = half(t, in, 0, cursor, first, second);
  const Half b = half(t, in, 1, cursor, first, second);
  const uint32_t two = a.two | b.two << 4;
  return (a.scalar | b.scalar << 4) |
         computePieces(first, second, two, out.red, out.green, out.blue, out.transmittance);
}

}  // namespace tet::exact_batch
