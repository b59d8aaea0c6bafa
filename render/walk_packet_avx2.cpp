// SPDX-License-Identifier: AGPL-3.0-or-later
// The walk's packet kernel for AVX2 (render/walk_packet.h), for CPUs that have AVX2 but not
// AVX-512. Built with -mavx2 (render/CMakeLists.txt) and called only where the CPU has it.
// The step is render/walk_packet_step.h's, the AVX-512 kernel's, on the primitives below.
// AVX2 has no mask registers and no 512-bit registers: a packet's eight doubles are two
// 256-bit halves, its eight ids one register, and a lane set is a vector mask (all ones or
// zeros per lane: what blends want), bits only where a loop or a branch wants them. Masked
// stores are blends into the packet's own arrays (no one else writes them; AMD's vmaskmov
// stores are slow). A tet's record and a vertex's coordinates come in by whole loads,
// transposed in registers.
#include <immintrin.h>

#include <cstddef>

#include "render/walk_packet.h"
#include "render/walk_packet_step.h"

namespace tet::walk_packet {

static_assert(kLanes == 8, "two 256-bit halves of doubles, one 256-bit register of ids");

namespace {

struct Avx2 {
  using I = __m256i;
  // Eight doubles: lanes 0–3, 4–7; a lane set over them, likewise.
  struct V {
    __m256d lo, hi;
  };
  struct DM {
    __m256d lo, hi;
  };
  using IM = __m256i;  // eight 32-bit lanes, all ones or zeros
  struct Counts {
    I lo, hi;
  };

  static V ld(const double* p) { return {_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4)}; }
  static void put(double* p, V v) { _mm256_store_pd(p, v.lo), _mm256_store_pd(p + 4, v.hi); }
  static V splat(double x) { return {_mm256_set1_pd(x), _mm256_set1_pd(x)}; }
  static V add(V a, V b) { return {_mm256_add_pd(a.lo, b.lo), _mm256_add_pd(a.hi, b.hi)}; }
  static V sub(V a, V b) { return {_mm256_sub_pd(a.lo, b.lo), _mm256_sub_pd(a.hi, b.hi)}; }
  static V mul(V a, V b) { return {_mm256_mul_pd(a.lo, b.lo), _mm256_mul_pd(a.hi, b.hi)}; }
  static V div(V a, V b) { return {_mm256_div_pd(a.lo, b.lo), _mm256_div_pd(a.hi, b.hi)}; }
  static V bitXor(V a, V b) { return {_mm256_xor_pd(a.lo, b.lo), _mm256_xor_pd(a.hi, b.hi)}; }
  static V abs(V a) {
    const __m256d sign = _mm256_set1_pd(-0.0);
    return {_mm256_andnot_pd(sign, a.lo), _mm256_andnot_pd(sign, a.hi)};
  }
  // The lanes where `a op b` (an ordered, quiet predicate of _mm256_cmp_pd).
  template <int kOp>
  static DM cmp(V a, V b) {
    return {_mm256_cmp_pd(a.lo, b.lo, kOp), _mm256_cmp_pd(a.hi, b.hi, kOp)};
  }
  // Selects b where m is set, else a.
  static V pick(DM m, V a, V b) {
    return {_mm256_blendv_pd(a.lo, b.lo, m.lo), _mm256_blendv_pd(a.hi, b.hi, m.hi)};
  }
  static V maskz(DM m, V a) { return {_mm256_and_pd(m.lo, a.lo), _mm256_and_pd(m.hi, a.hi)}; }
  // Lanes of m from v, the others as they were.
  static void st(double* p, DM m, V v) {
    const V merged = pick(m, ld(p), v);
    _mm256_storeu_pd(p, merged.lo);
    _mm256_storeu_pd(p + 4, merged.hi);
  }

  static DM all() {
    const __m256d ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    return {ones, ones};
  }
  static DM both(DM a, DM b) { return {_mm256_and_pd(a.lo, b.lo), _mm256_and_pd(a.hi, b.hi)}; }
  static DM either(DM a, DM b) { return {_mm256_or_pd(a.lo, b.lo), _mm256_or_pd(a.hi, b.hi)}; }
  static DM butNot(DM a, DM b) {
    return {_mm256_andnot_pd(b.lo, a.lo), _mm256_andnot_pd(b.hi, a.hi)};
  }
  static uint32_t bits(DM m) {
    return uint32_t(_mm256_movemask_pd(m.lo)) | uint32_t(_mm256_movemask_pd(m.hi)) << 4;
  }
  static DM fromBits(uint32_t m) {
    const I bit = _mm256_setr_epi64x(1, 2, 4, 8);
    auto half = [&](uint32_t b) {
      return _mm256_castsi256_pd(
          _mm256_cmpeq_epi64(_mm256_and_si256(_mm256_set1_epi64x(b), bit), bit));
    };
    return {half(m & 15u), half(m >> 4)};
  }
  static DM widen(IM m) {
    return {_mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_castsi256_si128(m))),
            _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_extracti128_si256(m, 1)))};
  }
  static IM narrow(DM m) {
    // The low 32 bits of each 64-bit lane (all ones or zeros like the rest), lanes in order.
    const __m256 pairs = _mm256_shuffle_ps(_mm256_castpd_ps(m.lo), _mm256_castpd_ps(m.hi), 0x88);
    return _mm256_permute4x64_epi64(_mm256_castps_si256(pairs), 0xd8);
  }

  static I ldi(const uint32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const I*>(p)); }
  static I ldi(const int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const I*>(p)); }
  static void sti(uint32_t* p, IM m, I v) {
    _mm256_storeu_si256(reinterpret_cast<I*>(p), picki(m, ldi(p), v));
  }
  static I picki(IM m, I a, I b) { return _mm256_blendv_epi8(a, b, m); }
  static I keepWhere(IM m, I v) { return _mm256_and_si256(m, v); }
  static I zeroWhere(IM m, I v) { return _mm256_andnot_si256(m, v); }
  static IM eqi(I a, I b) { return _mm256_cmpeq_epi32(a, b); }
  // Unsigned a < b, lane by lane (signed compare of both with the top bit flipped).
  static IM ltu(I a, I b) {
    const I top = _mm256_set1_epi32(int(0x80000000u));
    return _mm256_cmpgt_epi32(_mm256_xor_si256(b, top), _mm256_xor_si256(a, top));
  }
  static IM nonzero(I a) {
    return _mm256_xor_si256(eqi(a, _mm256_setzero_si256()), _mm256_set1_epi32(-1));
  }

  static Counts ld64(const uint64_t* p) {
    return {_mm256_loadu_si256(reinterpret_cast<const I*>(p)),
            _mm256_loadu_si256(reinterpret_cast<const I*>(p + 4))};
  }
  static Counts plusOne(Counts c) {
    const I one = _mm256_set1_epi64x(1);
    return {_mm256_add_epi64(c.lo, one), _mm256_add_epi64(c.hi, one)};
  }
  // Lanes whose count is above `bound` (counts stay far below 2^63: signed compare).
  static DM above(Counts c, uint64_t bound) {
    const I b = _mm256_set1_epi64x(int64_t(bound));
    return {_mm256_castsi256_pd(_mm256_cmpgt_epi64(c.lo, b)),
            _mm256_castsi256_pd(_mm256_cmpgt_epi64(c.hi, b))};
  }
  static void st64(uint64_t* p, DM m, Counts c) {
    const Counts old = ld64(p);
    auto merge = [](I a, I b, __m256d k) {
      return _mm256_castpd_si256(
          _mm256_blendv_pd(_mm256_castsi256_pd(a), _mm256_castsi256_pd(b), k));
    };
    _mm256_storeu_si256(reinterpret_cast<I*>(p), merge(old.lo, c.lo, m.lo));
    _mm256_storeu_si256(reinterpret_cast<I*>(p + 4), merge(old.hi, c.hi, m.hi));
  }

  // Four 32-bit words at records + base (a tet's vertex ids, or its face codes): each live
  // lane's 16-byte record loaded whole (the others read record 0), the eight transposed into
  // one register per word.
  static void quad(const uint32_t* records, I base, IM live, I& id0, I& id1, I& id2, I& id3) {
    const auto* tets = reinterpret_cast<const int*>(records);
    alignas(32) uint32_t at[kLanes];
    _mm256_store_si256(reinterpret_cast<I*>(at), _mm256_and_si256(live, base));
    auto record = [&](int l) {
      return _mm_loadu_si128(reinterpret_cast<const __m128i*>(tets + at[l]));
    };
    auto pairOf = [&](int l) { return _mm256_set_m128i(record(l + 4), record(l)); };
    const I r0 = pairOf(0), r1 = pairOf(1), r2 = pairOf(2), r3 = pairOf(3);
    const I t0 = _mm256_unpacklo_epi32(r0, r1), t1 = _mm256_unpackhi_epi32(r0, r1);
    const I t2 = _mm256_unpacklo_epi32(r2, r3), t3 = _mm256_unpackhi_epi32(r2, r3);
    id0 = _mm256_unpacklo_epi64(t0, t2), id1 = _mm256_unpackhi_epi64(t0, t2);
    id2 = _mm256_unpacklo_epi64(t1, t3), id3 = _mm256_unpackhi_epi64(t1, t3);
  }
  // Vertex d's coordinates along the lanes' frame axes (kx, ky, kz), and its scalar: each
  // live lane's x, y, z loaded whole (the fourth double masked off) and transposed, then
  // the lane's axes picked.
  static void vertex(const Mesh& m, const Packet& p, I d, DM /*same*/, IM live, V& x, V& y,
                     V& z, V& s) {
    alignas(32) uint32_t at[kLanes];
    const I dLive = _mm256_and_si256(live, d);
    _mm256_store_si256(reinterpret_cast<I*>(at),
                       _mm256_add_epi32(_mm256_slli_epi32(dLive, 1), dLive));
    const I xyz = _mm256_setr_epi64x(-1, -1, -1, 0);
    auto point = [&](int l) { return _mm256_maskload_pd(m.positions + at[l], xyz); };
    auto transposed = [&](int l, __m256d& px, __m256d& py, __m256d& pz) {
      const __m256d p0 = point(l), p1 = point(l + 1), p2 = point(l + 2), p3 = point(l + 3);
      const __m256d xz01 = _mm256_unpacklo_pd(p0, p1), y01 = _mm256_unpackhi_pd(p0, p1);
      const __m256d xz23 = _mm256_unpacklo_pd(p2, p3), y23 = _mm256_unpackhi_pd(p2, p3);
      px = _mm256_permute2f128_pd(xz01, xz23, 0x20);
      py = _mm256_permute2f128_pd(y01, y23, 0x20);
      pz = _mm256_permute2f128_pd(xz01, xz23, 0x31);
    };
    V px, py, pz;
    transposed(0, px.lo, py.lo, pz.lo);
    transposed(4, px.hi, py.hi, pz.hi);
    // The lanes of an int32 array equal to `value`, as a lane set over doubles.
    auto equals = [](const int32_t* q, int value) {
      const I v = _mm256_set1_epi64x(value);
      auto half = [&](const int32_t* h) {
        const I wide = _mm256_cvtepi32_epi64(_mm_loadu_si128(reinterpret_cast<const __m128i*>(h)));
        return _mm256_castsi256_pd(_mm256_cmpeq_epi64(wide, v));
      };
      return DM{half(q), half(q + 4)};
    };
    auto coord = [&](const int32_t* axis) {
      return pick(equals(axis, 0), pick(equals(axis, 1), pz, py), px);
    };
    x = coord(p.kx), y = coord(p.ky), z = coord(p.kz);
    // (Masked gathers: the plain ones start from an undefined register, which GCC 12 reports
    // as used uninitialised, its bug 105593.)
    const __m256d zero = _mm256_setzero_pd(), ones = all().lo;
    s = {_mm256_mask_i32gather_pd(zero, m.scalars, _mm256_castsi256_si128(dLive), ones, 8),
         _mm256_mask_i32gather_pd(zero, m.scalars, _mm256_extracti128_si256(dLive, 1), ones, 8)};
  }
  // Each lane's tet's byte of Mesh::faceAhead (read as 32 bits: the array has room past
  // its end).
  static I faceAhead(const Mesh& m, I tet, IM live) {
    return _mm256_and_si256(
        _mm256_mask_i32gather_epi32(_mm256_setzero_si256(),
                                    reinterpret_cast<const int*>(m.faceAhead), tet, live, 1),
        _mm256_set1_epi32(0xff));
  }
};

}  // namespace

Results runAvx2(const Mesh& m, Packet* packets, uint32_t active) {
  return runWith<Avx2>(m, packets, active);
}

}  // namespace tet::walk_packet
