// SPDX-License-Identifier: AGPL-3.0-or-later
// The walk's packet kernel for AVX-512 (render/walk_packet.h): eight rays' fast steps in one
// pass of vector instructions, their crossings integrated by the integrator's batch call
// (Mesh::integrate) and composited here. Built with -mavx512f -mavx512dq -mavx512vl
// (render/CMakeLists.txt) and called only where the CPU has them. The step is
// render/walk_packet_step.h's, on the primitives below: eight doubles a register, lane sets
// in mask registers, masked loads and stores, gathers.
#include <immintrin.h>

#include <cstddef>

#include "render/walk_packet.h"
#include "render/walk_packet_step.h"

namespace tet::walk_packet {
namespace {

struct Avx512 {
  using V = __m512d;
  using DM = __mmask8;
  using IM = __mmask8;
  using I = __m256i;
  using Counts = __m512i;

  static V ld(const double* p) { return _mm512_loadu_pd(p); }
  static void put(double* p, V v) { _mm512_store_pd(p, v); }
  static V splat(double x) { return _mm512_set1_pd(x); }
  static V add(V a, V b) { return _mm512_add_pd(a, b); }
  static V sub(V a, V b) { return _mm512_sub_pd(a, b); }
  static V mul(V a, V b) { return _mm512_mul_pd(a, b); }
  static V div(V a, V b) { return _mm512_div_pd(a, b); }
  static V bitXor(V a, V b) { return _mm512_xor_pd(a, b); }
  static V abs(V a) { return _mm512_abs_pd(a); }
  template <int kOp>
  static DM cmp(V a, V b) {
    return _mm512_cmp_pd_mask(a, b, kOp);
  }
  // Selects b where m is set, else a.
  static V pick(DM m, V a, V b) { return _mm512_mask_blend_pd(m, a, b); }
  static V maskz(DM m, V a) { return _mm512_maskz_mov_pd(m, a); }
  static void st(double* p, DM m, V v) { _mm512_mask_storeu_pd(p, m, v); }

  static DM all() { return DM(0xff); }
  static DM both(DM a, DM b) { return DM(a & b); }
  static DM either(DM a, DM b) { return DM(a | b); }
  static DM butNot(DM a, DM b) { return DM(a & ~b); }
  static uint32_t bits(DM m) { return m; }
  static DM fromBits(uint32_t b) { return DM(b); }
  static DM widen(IM m) { return m; }
  static IM narrow(DM m) { return m; }

  static I ldi(const uint32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const I*>(p)); }
  static I ldi(const int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const I*>(p)); }
  static void sti(uint32_t* p, IM m, I v) { _mm256_mask_storeu_epi32(p, m, v); }
  static I picki(IM m, I a, I b) { return _mm256_mask_blend_epi32(m, a, b); }
  static I keepWhere(IM m, I v) { return _mm256_maskz_mov_epi32(m, v); }
  static I zeroWhere(IM m, I v) { return _mm256_maskz_mov_epi32(IM(~m), v); }
  static IM eqi(I a, I b) { return _mm256_cmpeq_epi32_mask(a, b); }
  static IM ltu(I a, I b) { return _mm256_cmplt_epu32_mask(a, b); }
  static IM nonzero(I a) { return _mm256_test_epi32_mask(a, a); }

  static Counts ld64(const uint64_t* p) { return _mm512_loadu_si512(p); }
  static Counts plusOne(Counts c) { return _mm512_add_epi64(c, _mm512_set1_epi64(1)); }
  static DM above(Counts c, uint64_t bound) {
    return _mm512_cmpgt_epu64_mask(c, _mm512_set1_epi64(int64_t(bound)));
  }
  static void st64(uint64_t* p, DM m, Counts c) { _mm512_mask_storeu_epi64(p, m, c); }

  // Four 32-bit words at records + base (a tet's vertex ids, or its face codes) in two
  // 64-bit gathers (words 0 and 1, words 2 and 3 of each lane).
  // (Masked forms: the unmasked ones start from an undefined register, which GCC 12 reports
  // as used uninitialised, its bug 105593.)
  static void quad(const uint32_t* records, I base, IM live, I& w0, I& w1, I& w2, I& w3) {
    const auto* words = reinterpret_cast<const long long*>(records);
    const I pair = _mm256_srli_epi32(base, 1);
    const __m512i zero64 = _mm512_setzero_si512();
    const __m512i low = _mm512_mask_i32gather_epi64(zero64, live, pair, words, 8);
    const __m512i high = _mm512_mask_i32gather_epi64(
        zero64, live, _mm256_add_epi32(pair, _mm256_set1_epi32(1)), words, 8);
    auto lower = [&](__m512i v) { return _mm512_maskz_cvtepi64_epi32(all(), v); };
    auto upper = [&](__m512i v) { return lower(_mm512_maskz_srli_epi64(all(), v, 32)); };
    w0 = lower(low), w1 = upper(low), w2 = lower(high), w3 = upper(high);
  }
  // Vertex d's coordinates along the lanes' frame axes (kx, ky, kz), and its scalar.
  static void vertex(const Mesh& m, const Packet& p, I d, DM live, IM /*same*/, V& x, V& y,
                     V& z, V& s) {
    const V zero = _mm512_setzero_pd();
    const I at = _mm256_add_epi32(_mm256_slli_epi32(d, 1), d);
    auto coord = [&](const int32_t* axis) {
      return _mm512_mask_i32gather_pd(zero, live, _mm256_add_epi32(at, ldi(axis)), m.positions, 8);
    };
    x = coord(p.kx), y = coord(p.ky), z = coord(p.kz);
    s = _mm512_mask_i32gather_pd(zero, live, d, m.scalars, 8);
  }
  // Each lane's tet's byte of Mesh::faceAhead (read as 32 bits: the array has room past
  // its end).
  static I faceAhead(const Mesh& m, I tet, IM live) {
    return _mm256_and_si256(_mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), live, tet,
                                                         reinterpret_cast<const int*>(m.faceAhead), 1),
                            _mm256_set1_epi32(0xff));
  }
};

}  // namespace

Results run(const Mesh& m, Packet* packets, uint32_t active) {
  return runWith<Avx512>(m, packets, active);
}

}  // namespace tet::walk_packet
