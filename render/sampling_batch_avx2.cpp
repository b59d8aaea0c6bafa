// SPDX-License-Identifier: AGPL-3.0-or-later
// The `samples` N = 1 batch for AVX2 (render/sampling_batch.h): the AVX-512 batch
// (sampling_batch_avx512.cpp), operation for operation, four lanes a register, half a batch
// at a time, the knots' fields by gathers. Built with -mavx2 (render/CMakeLists.txt), called
// only where the CPU has it. Each operation is the scalar one's, in its order, on doubles (no
// contraction: the build's -ffp-contract=off), written out here or in
// render/sampling_batch_math.h (shared with the AVX-512 batch) rather than called (see
// render/exact_kernel.h on inline functions in a unit of another instruction set).
#include <immintrin.h>

#include "render/avx2_lanes.h"

#include "render/sampling_batch.h"
#include "render/sampling_batch_math.h"

namespace tet::sampling_batch {
namespace {

using V = __m256d;  // four lanes; masks are the same type (all ones or zeros per lane)
using I = __m128i;  // four 32-bit lanes

inline V both(V a, V b) { return _mm256_and_pd(a, b); }
inline V butNot(V a, V b) { return _mm256_andnot_pd(b, a); }  // a & ~b
using avx2_lanes::bits, avx2_lanes::ltu, avx2_lanes::widen;

// The primitives of sampling_batch_math.h, which the batch below uses too.
struct Ops {
  using V = __m256d;
  static V splat(double x) { return _mm256_set1_pd(x); }
  static V add(V a, V b) { return _mm256_add_pd(a, b); }
  static V sub(V a, V b) { return _mm256_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm256_mul_pd(a, b); }
  static V negate(V a) { return _mm256_xor_pd(a, _mm256_set1_pd(-0.0)); }
  static V less(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
  static V pick(V m, V a, V b) { return _mm256_blendv_pd(a, b, m); }
  static V aboveHalfLn2(V tau, V x) {
    return _mm256_andnot_pd(_mm256_cmp_pd(tau, _mm256_set1_pd(0.34657359027997264), _CMP_LE_OQ), x);
  }
  // n is a whole number in −1022 … 0 here: through 32 bits, exactly.
  static V powerOfTwo(V n) {
    const __m256i exponent = _mm256_add_epi64(_mm256_cvtepi32_epi64(_mm256_cvttpd_epi32(n)),
                                              _mm256_set1_epi64x(1023));
    return _mm256_castsi256_pd(_mm256_slli_epi64(exponent, 52));
  }
};
inline V opacityOf(V tau) { return tet::sampling_batch::opacityOf<Ops>(tau); }

// Lanes 4h … 4h + 3 of the batch; returns the scalar lanes' bits (0–3).
uint32_t half(const Knots& knots, const ExactIntegrator::BatchLanes& in, uint32_t lanes, int h,
              const uint32_t* cursors, ExactIntegrator::BatchResult& out) {
  const int o = 4 * h;
  const V zero = _mm256_setzero_pd(), one = Ops::splat(1.0);
  const __m256i bit = _mm256_setr_epi64x(1, 2, 4, 8);
  const V live = _mm256_castsi256_pd(_mm256_cmpeq_epi64(
      _mm256_and_si256(_mm256_set1_epi64x((lanes >> o) & 15u), bit), bit));
  const V sa = _mm256_load_pd(in.sEnter + o), sb = _mm256_load_pd(in.sExit + o);
  const V piece = Ops::sub(_mm256_load_pd(in.tExit + o), _mm256_load_pd(in.tEnter + o));
  const V positive = both(live, _mm256_cmp_pd(piece, zero, _CMP_GT_OQ));
  const V diff = Ops::sub(sb, sa);
  const V finite = _mm256_cmp_pd(Ops::sub(diff, diff), zero, _CMP_EQ_OQ);
  uint32_t scalar = bits(butNot(positive, finite));
  V work = both(positive, finite);
  // The cursors: (colour, opacity) pairs, one 64-bit pair per lane.
  const __m256i pairs = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(cursors + 2 * o));
  auto column = [&](int first) {
    return _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(
        pairs, _mm256_setr_epi32(first, first + 2, first + 4, first + 6, 0, 0, 0, 0)));
  };
  const I colorHint = column(0), opacityHint = column(1);
  // Knot k's field of each lane (the lanes outside `want` read knot 0).
  auto fetch = [&](const double* row, I k, V want) {
    return _mm256_mask_i32gather_pd(zero, row, k, want, 8);
  };
  // A knot list's hinted segment [lo, hi): lanes where hi is in 1 … count − 1 and s strictly
  // inside, and the interpolation weight there.
  struct Segment {
    V inside, w;
    I lo, hi;
  };
  auto segment = [&](I hint, uint32_t count, const double* s, V want) {
    const V valid = both(want, widen(_mm_and_si128(ltu(_mm_setzero_si128(), hint),
                                                   ltu(hint, _mm_set1_epi32(int(count))))));
    const I hi = hint, lo = _mm_sub_epi32(hint, _mm_set1_epi32(1));
    const V loS = fetch(s, lo, valid), upS = fetch(s, hi, valid);
    const V inside = both(both(valid, Ops::less(loS, sa)), Ops::less(sa, upS));
    const V w = _mm256_div_pd(Ops::sub(sa, loS), Ops::sub(upS, loS));
    return Segment{inside, w, lo, hi};
  };
  auto lerp = [&](const Segment& g, const double* row) {
    const V lo = fetch(row, g.lo, g.inside), up = fetch(row, g.hi, g.inside);
    return Ops::add(lo, Ops::mul(g.w, Ops::sub(up, lo)));
  };
  using R = Knots::Row;
  const uint32_t nO = knots.opacityCount, nC = knots.colorCount;
  const Segment op = segment(opacityHint, nO, knots.row(R::kOpacityS), work);
  scalar |= bits(butNot(work, op.inside));
  work = both(work, op.inside);
  const V alpha = lerp(op, knots.row(R::kAlpha));
  // `if (alpha <= 0) return;`: the rest where it is not (NaN included), {0, 1} elsewhere.
  const V shown = both(work, _mm256_cmp_pd(alpha, zero, _CMP_NLE_UQ));
  const Segment c = segment(colorHint, nC, knots.row(R::kColorS), shown);
  scalar |= bits(butNot(shown, c.inside));
  const V lit = both(shown, c.inside);
  const V opacity = opacityOf(Ops::mul(Ops::mul(alpha, Ops::splat(knots.invUnit)), piece));
  const V weight = Ops::mul(one, opacity);  // T·opacity with T = 1, as the scalar has it
  auto channel = [&](R r) { return both(lit, Ops::add(zero, Ops::mul(weight, lerp(c, knots.row(r))))); };
  _mm256_store_pd(out.red + o, channel(R::kRed));
  _mm256_store_pd(out.green + o, channel(R::kGreen));
  _mm256_store_pd(out.blue + o, channel(R::kBlue));
  _mm256_store_pd(out.transmittance + o, Ops::pick(lit, one, Ops::mul(one, Ops::sub(one, opacity))));
  return scalar;
}

}  // namespace

uint32_t avx2(const Knots& knots, const ExactIntegrator::BatchLanes& in, uint32_t lanes,
              const uint32_t* cursors, ExactIntegrator::BatchResult& out) {
  return half(knots, in, lanes, 0, cursors, out) | half(knots, in, lanes, 1, cursors, out) << 4;
}

}  // namespace tet::sampling_batch
