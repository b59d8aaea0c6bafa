// SPDX-License-Identifier: AGPL-3.0-or-later
// The `samples` N = 1 batch for AVX2 (render/sampling_batch.h): the AVX-512 batch
// (sampling_batch_avx512.cpp), operation for operation, four lanes a register, half a batch
// at a time, the knots' fields by gathers. Built with -mavx2 (render/CMakeLists.txt), called
// only where the CPU has it. Each operation is the scalar one's, in its order, on doubles (no
// contraction: the build's -ffp-contract=off), written out here rather than called (see
// render/exact_kernel.h on inline functions in a unit of another instruction set).
#include <immintrin.h>

#include "render/sampling_batch.h"

namespace tet::sampling_batch {
namespace {

using V = __m256d;  // four lanes; masks are the same type (all ones or zeros per lane)
using I = __m128i;  // four 32-bit lanes

inline V splat(double x) { return _mm256_set1_pd(x); }
inline V pick(V m, V a, V b) { return _mm256_blendv_pd(a, b, m); }  // b where m
inline V mul(V a, V b) { return _mm256_mul_pd(a, b); }
inline V add(V a, V b) { return _mm256_add_pd(a, b); }
inline V sub(V a, V b) { return _mm256_sub_pd(a, b); }
inline V both(V a, V b) { return _mm256_and_pd(a, b); }
inline V butNot(V a, V b) { return _mm256_andnot_pd(b, a); }  // a & ~b
inline V less(V a, V b) { return _mm256_cmp_pd(a, b, _CMP_LT_OQ); }
inline uint32_t bits(V m) { return uint32_t(_mm256_movemask_pd(m)); }
inline V widen(I m) { return _mm256_castsi256_pd(_mm256_cvtepi32_epi64(m)); }
// Unsigned a < b.
inline I ltu(I a, I b) {
  const I top = _mm_set1_epi32(int(0x80000000u));
  return _mm_cmpgt_epi32(_mm_xor_si128(b, top), _mm_xor_si128(a, top));
}

// expm1(r)/r, Estrin's scheme term for term as expm1OverR().
inline V expm1OverR(V r) {
  double c[13];
  double factorial = 1.0;
  for (int k = 0; k < 13; ++k) c[k] = 1.0 / (factorial *= k + 1);
  auto k = [&](int i) { return splat(c[i]); };
  const V r2 = mul(r, r), r4 = mul(r2, r2), r8 = mul(r4, r4);
  const V a0 = add(k(0), mul(k(1), r)), a1 = add(k(2), mul(k(3), r)), a2 = add(k(4), mul(k(5), r));
  const V a3 = add(k(6), mul(k(7), r)), a4 = add(k(8), mul(k(9), r)), a5 = add(k(10), mul(k(11), r));
  const V b0 = add(a0, mul(a1, r2)), b1 = add(a2, mul(a3, r2)), b2 = add(a4, mul(a5, r2));
  return add(add(b0, mul(b1, r4)), mul(add(b2, mul(k(12), r4)), r8));
}

// expDecay(τ).opacity, as there.
inline V opacityOf(V tau) {
  const V kHalfLn2 = splat(0.34657359027997264);
  const V kInvLn2 = splat(1.4426950408889634);
  const V kLn2Hi = splat(6.93147180369123816490e-01);
  const V kLn2Lo = splat(1.90821492927058770002e-10);
  const V kShift = splat(6755399441055744.0);
  const V cap = splat(708.0);
  const V capped = pick(less(cap, tau), tau, cap);  // std::min(τ, 708)
  const V x = _mm256_xor_pd(capped, splat(-0.0));
  const V rounded = sub(add(mul(x, kInvLn2), kShift), kShift);
  const V n = butNot(rounded, _mm256_cmp_pd(tau, kHalfLn2, _CMP_LE_OQ));
  const V r = sub(sub(x, mul(n, kLn2Hi)), mul(n, kLn2Lo));
  // n is a whole number in −1022 … 0 here: through 32 bits, exactly.
  const __m256i exponent =
      _mm256_add_epi64(_mm256_cvtepi32_epi64(_mm256_cvttpd_epi32(n)), _mm256_set1_epi64x(1023));
  const V scale = _mm256_castsi256_pd(_mm256_slli_epi64(exponent, 52));
  const V scaledP = mul(mul(scale, r), expm1OverR(r));
  return sub(sub(splat(1.0), scale), scaledP);
}

// Lanes 4h … 4h + 3 of the batch; returns the scalar lanes' bits (0–3).
uint32_t half(const Knots& knots, const ExactIntegrator::BatchLanes& in, uint32_t lanes, int h,
              const uint32_t* cursors, ExactIntegrator::BatchResult& out) {
  const int o = 4 * h;
  const V zero = _mm256_setzero_pd(), one = splat(1.0);
  const __m256i bit = _mm256_setr_epi64x(1, 2, 4, 8);
  const V live = _mm256_castsi256_pd(_mm256_cmpeq_epi64(
      _mm256_and_si256(_mm256_set1_epi64x((lanes >> o) & 15u), bit), bit));
  const V sa = _mm256_load_pd(in.sEnter + o), sb = _mm256_load_pd(in.sExit + o);
  const V piece = sub(_mm256_load_pd(in.tExit + o), _mm256_load_pd(in.tEnter + o));
  const V positive = both(live, _mm256_cmp_pd(piece, zero, _CMP_GT_OQ));
  const V diff = sub(sb, sa);
  const V finite = _mm256_cmp_pd(sub(diff, diff), zero, _CMP_EQ_OQ);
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
    const V inside = both(both(valid, less(loS, sa)), less(sa, upS));
    const V w = _mm256_div_pd(sub(sa, loS), sub(upS, loS));
    return Segment{inside, w, lo, hi};
  };
  auto lerp = [&](const Segment& g, const double* row) {
    const V lo = fetch(row, g.lo, g.inside), up = fetch(row, g.hi, g.inside);
    return add(lo, mul(g.w, sub(up, lo)));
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
  const V opacity = opacityOf(mul(mul(alpha, splat(knots.invUnit)), piece));
  const V weight = mul(one, opacity);  // T·opacity with T = 1, as the scalar has it
  auto channel = [&](R r) { return both(lit, add(zero, mul(weight, lerp(c, knots.row(r))))); };
  _mm256_store_pd(out.red + o, channel(R::kRed));
  _mm256_store_pd(out.green + o, channel(R::kGreen));
  _mm256_store_pd(out.blue + o, channel(R::kBlue));
  _mm256_store_pd(out.transmittance + o, pick(lit, one, mul(one, sub(one, opacity))));
  return scalar;
}

}  // namespace

uint32_t avx2(const Knots& knots, const ExactIntegrator::BatchLanes& in, uint32_t lanes,
              const uint32_t* cursors, ExactIntegrator::BatchResult& out) {
  return half(knots, in, lanes, 0, cursors, out) | half(knots, in, lanes, 1, cursors, out) << 4;
}

}  // namespace tet::sampling_batch
