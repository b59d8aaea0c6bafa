// SPDX-License-Identifier: AGPL-3.0-or-later
// The `samples` N = 1 batch for AVX-512 (render/sampling_batch.h). Built with -mavx512f
// -mavx512dq -mavx512vl (render/CMakeLists.txt), called only where the CPU has them. Each
// operation is the scalar one's, in its order, on doubles (no contraction: the build's
// -ffp-contract=off): SamplingIntegrator::addSample and TransferFunction's inline hinted
// lookups written out here, expDecay's opacity shared with the AVX2 batch
// (render/sampling_batch_math.h), rather than called (see render/exact_kernel.h on inline
// functions in a unit of another instruction set).
#include <immintrin.h>

#include "render/sampling_batch.h"
#include "render/sampling_batch_math.h"

namespace tet::sampling_batch {
namespace {

using V = __m512d;
using I = __m256i;
using M = __mmask8;
constexpr M kAll = 0xff;

inline V ld(const double* p) { return _mm512_loadu_pd(p); }

// The primitives of sampling_batch_math.h, which the batch below uses too.
struct Ops {
  using V = __m512d;
  static V splat(double x) { return _mm512_set1_pd(x); }
  static V add(V a, V b) { return _mm512_add_pd(a, b); }
  static V sub(V a, V b) { return _mm512_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm512_mul_pd(a, b); }
  static V negate(V a) { return _mm512_xor_pd(a, _mm512_set1_pd(-0.0)); }
  static M less(V a, V b) { return _mm512_cmp_pd_mask(a, b, _CMP_LT_OQ); }
  static V pick(M m, V a, V b) { return _mm512_mask_blend_pd(m, a, b); }
  static V aboveHalfLn2(V tau, V x) {
    return _mm512_maskz_mov_pd(
        M(~_mm512_cmp_pd_mask(tau, _mm512_set1_pd(0.34657359027997264), _CMP_LE_OQ)), x);
  }
  static V powerOfTwo(V n) {
    const __m512i exponent =
        _mm512_add_epi64(_mm512_maskz_cvttpd_epi64(kAll, n), _mm512_set1_epi64(1023));
    return _mm512_castsi512_pd(_mm512_maskz_slli_epi64(kAll, exponent, 52));
  }
};
inline V opacityOf(V tau) { return tet::sampling_batch::opacityOf<Ops>(tau); }

}  // namespace

uint32_t avx512(const Knots& knots, const ExactIntegrator::BatchLanes& in, uint32_t lanes,
                const uint32_t* cursors, ExactIntegrator::BatchResult& out) {
  const V zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
  const M live = M(lanes);
  const V sa = ld(in.sEnter), sb = ld(in.sExit);
  const V piece = Ops::sub(ld(in.tExit), ld(in.tEnter));
  const M positive = live & _mm512_cmp_pd_mask(piece, zero, _CMP_GT_OQ);
  const V diff = Ops::sub(sb, sa);
  const M finite = _mm512_cmp_pd_mask(Ops::sub(diff, diff), zero, _CMP_EQ_OQ);
  uint32_t scalar = uint32_t(positive & M(~finite));
  M work = positive & finite;
  // The cursors: (colour, opacity) pairs, one 64-bit pair per lane.
  // (Zero-masked forms: the plain ones start from an undefined register, which GCC 12
  // reports as used uninitialised, its bug 105593.)
  const __m512i pairs = _mm512_loadu_si512(cursors);
  const I colorHint = _mm512_maskz_cvtepi64_epi32(kAll, pairs);
  const I opacityHint = _mm512_maskz_cvtepi64_epi32(kAll, _mm512_maskz_srli_epi64(kAll, pairs, 32));
  // Knot k's field of each lane: a permute of the row with at most 16 knots, else a gather.
  struct Index {
    I k32;
    __m512i k64;
  };
  auto indexOf = [&](I k) { return Index{k, _mm512_maskz_cvtepu32_epi64(kAll, k)}; };
  auto fetch = [&](const double* row, uint32_t count, const Index& k, M want) {
    if (count <= 16)
      return _mm512_permutex2var_pd(ld(row), k.k64, ld(row + 8));  // (low 4 bits of k)
    return _mm512_mask_i32gather_pd(zero, want, k.k32, row, 8);
  };
  // A knot list's hinted segment [lo, hi): lanes where hi is in 1 … count − 1 and s strictly
  // inside, and the interpolation weight there.
  struct Segment {
    M inside;
    V w;
    Index lo, hi;
  };
  auto segment = [&](I hint, uint32_t count, const double* s, M want) {
    const M valid = want & _mm256_cmpgt_epu32_mask(hint, _mm256_setzero_si256()) &
                    _mm256_cmplt_epu32_mask(hint, _mm256_set1_epi32(int(count)));
    const Index hi = indexOf(hint), lo = indexOf(_mm256_sub_epi32(hint, _mm256_set1_epi32(1)));
    const V loS = fetch(s, count, lo, valid), upS = fetch(s, count, hi, valid);
    const M inside = valid & Ops::less(loS, sa) & Ops::less(sa, upS);
    const V w = _mm512_div_pd(Ops::sub(sa, loS), Ops::sub(upS, loS));
    return Segment{inside, w, lo, hi};
  };
  auto lerp = [&](const Segment& g, const double* row, uint32_t count) {
    const V lo = fetch(row, count, g.lo, g.inside), up = fetch(row, count, g.hi, g.inside);
    return Ops::add(lo, Ops::mul(g.w, Ops::sub(up, lo)));
  };
  using R = Knots::Row;
  const uint32_t nO = knots.opacityCount, nC = knots.colorCount;
  const Segment o = segment(opacityHint, nO, knots.row(R::kOpacityS), work);
  scalar |= uint32_t(work & M(~o.inside));
  work &= o.inside;
  const V alpha = lerp(o, knots.row(R::kAlpha), nO);
  // `if (alpha <= 0) return;`: the rest where it is not (NaN included), {0, 1} elsewhere.
  const M shown = work & _mm512_cmp_pd_mask(alpha, zero, _CMP_NLE_UQ);
  const Segment c = segment(colorHint, nC, knots.row(R::kColorS), shown);
  scalar |= uint32_t(shown & M(~c.inside));
  const M lit = shown & c.inside;
  const V opacity = opacityOf(Ops::mul(Ops::mul(alpha, _mm512_set1_pd(knots.invUnit)), piece));
  const V weight = Ops::mul(one, opacity);  // T·opacity with T = 1, as the scalar has it
  auto channel = [&](R r) { return Ops::add(zero, Ops::mul(weight, lerp(c, knots.row(r), nC))); };
  _mm512_store_pd(out.red, _mm512_maskz_mov_pd(lit, channel(R::kRed)));
  _mm512_store_pd(out.green, _mm512_maskz_mov_pd(lit, channel(R::kGreen)));
  _mm512_store_pd(out.blue, _mm512_maskz_mov_pd(lit, channel(R::kBlue)));
  _mm512_store_pd(out.transmittance, Ops::pick(lit, one, Ops::mul(one, Ops::sub(one, opacity))));
  return scalar;
}

}  // namespace tet::sampling_batch
