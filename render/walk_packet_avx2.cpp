// SPDX-License-Identifier: AGPL-3.0-or-later
// The walk's packet kernel for AVX2 (render/walk_packet.h): the AVX-512 kernel's step
// (walk_packet_avx512.cpp), operation for operation, for CPUs that have AVX2 but not AVX-512.
// Built with -mavx2 (render/CMakeLists.txt) and called only where the CPU has it. AVX2 has no
// mask registers and no 512-bit registers: a packet's eight doubles are two 256-bit halves,
// its eight 32-bit ids one register, and a lane set is eight bits in an integer, turned into
// a vector mask where a blend wants one. Masked stores are blends into the packet's own
// arrays (no one else writes them; AMD's vmaskmov stores are slow). Every operation on a
// lane's doubles is the scalar step's, in its order, so a lane gives the scalar walk's bits.
#include <immintrin.h>

#include <cstddef>

#include "render/walk_packet.h"

namespace tet::walk_packet {

static_assert(kLanes == 8, "two 256-bit halves of doubles, one 256-bit register of ids");

namespace {

using I = __m256i;
using M = uint32_t;  // lane i at bit i

// Eight doubles (lanes 0–3, 4–7), and a lane set over them as two vector masks (all ones
// or all zeros per 64-bit lane: what blends and compares use; bits only where a branch or a
// loop over lanes wants them).
struct V {
  __m256d lo, hi;
};
struct VM {
  __m256d lo, hi;
};
inline V ld(const double* p) { return {_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4)}; }
inline V splat(double x) { return {_mm256_set1_pd(x), _mm256_set1_pd(x)}; }
inline V add(V a, V b) { return {_mm256_add_pd(a.lo, b.lo), _mm256_add_pd(a.hi, b.hi)}; }
inline V sub(V a, V b) { return {_mm256_sub_pd(a.lo, b.lo), _mm256_sub_pd(a.hi, b.hi)}; }
inline V mul(V a, V b) { return {_mm256_mul_pd(a.lo, b.lo), _mm256_mul_pd(a.hi, b.hi)}; }
inline V div(V a, V b) { return {_mm256_div_pd(a.lo, b.lo), _mm256_div_pd(a.hi, b.hi)}; }
inline V bitXor(V a, V b) { return {_mm256_xor_pd(a.lo, b.lo), _mm256_xor_pd(a.hi, b.hi)}; }
inline V abs(V a) {
  const __m256d sign = _mm256_set1_pd(-0.0);
  return {_mm256_andnot_pd(sign, a.lo), _mm256_andnot_pd(sign, a.hi)};
}
inline VM operator&(VM a, VM b) { return {_mm256_and_pd(a.lo, b.lo), _mm256_and_pd(a.hi, b.hi)}; }
inline VM operator|(VM a, VM b) { return {_mm256_or_pd(a.lo, b.lo), _mm256_or_pd(a.hi, b.hi)}; }
// a & ~b
inline VM andNot(VM a, VM b) { return {_mm256_andnot_pd(b.lo, a.lo), _mm256_andnot_pd(b.hi, a.hi)}; }
inline M bits(VM m) {
  return M(_mm256_movemask_pd(m.lo)) | M(_mm256_movemask_pd(m.hi)) << 4;
}
inline VM fromBits(M m) {
  const I bit = _mm256_setr_epi64x(1, 2, 4, 8);
  auto half = [&](M b) {
    return _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(_mm256_set1_epi64x(b), bit), bit));
  };
  return {half(m & 15u), half(m >> 4)};
}
// The lanes where `a op b` (an ordered, quiet predicate of _mm256_cmp_pd).
template <int kOp>
inline VM cmp(V a, V b) {
  return {_mm256_cmp_pd(a.lo, b.lo, kOp), _mm256_cmp_pd(a.hi, b.hi, kOp)};
}
// Selects b where m is set, else a.
inline V pick(VM m, V a, V b) {
  return {_mm256_blendv_pd(a.lo, b.lo, m.lo), _mm256_blendv_pd(a.hi, b.hi, m.hi)};
}
inline V maskz(VM m, V a) { return {_mm256_and_pd(m.lo, a.lo), _mm256_and_pd(m.hi, a.hi)}; }
// The masked stores: lanes of m from v, the others as they were (the packet is this
// thread's own).
inline void st(double* p, VM m, V v) {
  const V merged = pick(m, ld(p), v);
  _mm256_storeu_pd(p, merged.lo);
  _mm256_storeu_pd(p + 4, merged.hi);
}

// Eight 32-bit lanes, their masks (all ones or zeros per lane), and the conversions.
inline I ldi(const uint32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const I*>(p)); }
inline I ldi(const int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const I*>(p)); }
inline I picki(I m, I a, I b) { return _mm256_blendv_epi8(a, b, m); }
inline void sti(uint32_t* p, I m, I v) {
  _mm256_storeu_si256(reinterpret_cast<I*>(p), picki(m, ldi(p), v));
}
inline I eqi(I a, I b) { return _mm256_cmpeq_epi32(a, b); }
inline I nonzero(I a) {
  return _mm256_xor_si256(eqi(a, _mm256_setzero_si256()), _mm256_set1_epi32(-1));
}
// Unsigned a < b, lane by lane (signed compare of both with the top bit flipped).
inline I ltu(I a, I b) {
  const I top = _mm256_set1_epi32(int(0x80000000u));
  return _mm256_cmpgt_epi32(_mm256_xor_si256(b, top), _mm256_xor_si256(a, top));
}
inline VM widen(I m) {
  return {_mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_castsi256_si128(m))),
          _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_extracti128_si256(m, 1)))};
}
inline I narrow(VM m) {
  // The low 32 bits of each 64-bit lane (all ones or zeros like the rest), lanes in order.
  const __m256 pairs = _mm256_shuffle_ps(_mm256_castpd_ps(m.lo), _mm256_castpd_ps(m.hi), 0x88);
  return _mm256_permute4x64_epi64(_mm256_castps_si256(pairs), 0xd8);
}
// The lanes of an int32 array equal to `value`, as a double-lane mask.
inline VM equals(const int32_t* p, int value) {
  const I v = _mm256_set1_epi64x(value);
  auto half = [&](const int32_t* q) {
    const I wide = _mm256_cvtepi32_epi64(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q)));
    return _mm256_castsi256_pd(_mm256_cmpeq_epi64(wide, v));
  };
  return {half(p), half(p + 4)};
}

// std::max(a, b) as the scalar step has it: a < b ? b : a (so max(−0, 0) is −0, and NaN
// stays, bit for bit).
inline V maxOf(V a, V b) { return pick(cmp<_CMP_LT_OQ>(a, b), a, b); }

// Eight 64-bit counters and their masked update.
struct Counts {
  I lo, hi;
};
inline Counts ld64(const uint64_t* p) {
  return {_mm256_loadu_si256(reinterpret_cast<const I*>(p)),
          _mm256_loadu_si256(reinterpret_cast<const I*>(p + 4))};
}
inline Counts plusOne(Counts c) {
  const I one = _mm256_set1_epi64x(1);
  return {_mm256_add_epi64(c.lo, one), _mm256_add_epi64(c.hi, one)};
}
// Lanes whose count is above `bound` (counts stay far below 2^63: signed compare).
inline VM above(Counts c, uint64_t bound) {
  const I b = _mm256_set1_epi64x(int64_t(bound));
  return {_mm256_castsi256_pd(_mm256_cmpgt_epi64(c.lo, b)),
          _mm256_castsi256_pd(_mm256_cmpgt_epi64(c.hi, b))};
}
inline void st64(uint64_t* p, VM m, Counts c) {
  const Counts old = ld64(p);
  auto merge = [](I a, I b, __m256d k) {
    return _mm256_castpd_si256(_mm256_blendv_pd(_mm256_castsi256_pd(a), _mm256_castsi256_pd(b), k));
  };
  _mm256_storeu_si256(reinterpret_cast<I*>(p), merge(old.lo, c.lo, m.lo));
  _mm256_storeu_si256(reinterpret_cast<I*>(p + 4), merge(old.hi, c.hi, m.hi));
}

// orient2d(dx, dy, ex, ey) of render/orient2d.h, filter only: det and, where `decided`, its
// sign (positive where `positive`). Undecided lanes go back to the scalar step, whose exact
// path decides them.
inline V orient(V dx, V dy, V ex, V ey, VM& decided, VM& positive) {
  constexpr double kEps = 0x1p-53;
  constexpr double kBound = (3.0 + 16.0 * kEps) * kEps;
  const V l = mul(dx, ey), r = mul(dy, ex);
  const V det = sub(l, r);
  const V bound = mul(splat(kBound), add(abs(l), abs(r)));
  decided = cmp<_CMP_GT_OQ>(abs(det), bound);
  positive = cmp<_CMP_GT_OQ>(det, splat(0.0));
  return det;
}

// One step of every lane of `live`: what runAvx2() repeats.
[[gnu::always_inline]] inline Result step(const Mesh& m, Packet& p, M live) {
  const V zero = splat(0.0);
  const I zeroI = _mm256_setzero_si256();
  const I one = _mm256_set1_epi32(1), two = _mm256_set1_epi32(2), three = _mm256_set1_epi32(3);
  const int* tets = reinterpret_cast<const int*>(m.tets);
  const int* next = reinterpret_cast<const int*>(m.next);
  const int* flags = reinterpret_cast<const int*>(m.flags);
  const VM liveV = fromBits(live);
  const I liveI = narrow(liveV);
  ExactIntegrator::BatchLanes in;
  ExactIntegrator::BatchResult out;

  const I u = ldi(p.u), g = ldi(p.g);
  const I base = _mm256_slli_epi32(u, 2);
  // The tet's four ids: each live lane's 16-byte record loaded whole (the others read tet
  // 0), the eight transposed into one register per slot.
  alignas(32) uint32_t at4[kLanes];
  _mm256_store_si256(reinterpret_cast<I*>(at4), _mm256_and_si256(liveI, base));
  auto record = [&](int l) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(tets + at4[l]));
  };
  auto pairOf = [&](int l) { return _mm256_set_m128i(record(l + 4), record(l)); };
  const I r0 = pairOf(0), r1 = pairOf(1), r2 = pairOf(2), r3 = pairOf(3);
  const I t0 = _mm256_unpacklo_epi32(r0, r1), t1 = _mm256_unpackhi_epi32(r0, r1);
  const I t2 = _mm256_unpacklo_epi32(r2, r3), t3 = _mm256_unpackhi_epi32(r2, r3);
  const I id0 = _mm256_unpacklo_epi64(t0, t2), id1 = _mm256_unpackhi_epi64(t0, t2);
  const I id2 = _mm256_unpacklo_epi64(t1, t3), id3 = _mm256_unpackhi_epi64(t1, t3);
  const I d = picki(eqi(g, three), picki(eqi(g, two), picki(eqi(g, one), id0, id1), id2), id3);
  // project(d): the new vertex in the frame, and its scalar. Each lane's x, y, z loaded
  // whole (the fourth double masked off) and transposed, then the lane's axes picked.
  alignas(32) uint32_t at[kLanes];
  const I dLive = _mm256_and_si256(liveI, d);
  _mm256_store_si256(reinterpret_cast<I*>(at),
                     _mm256_add_epi32(_mm256_slli_epi32(dLive, 1), dLive));
  const I xyz = _mm256_setr_epi64x(-1, -1, -1, 0);
  auto point = [&](int l) { return _mm256_maskload_pd(m.positions + at[l], xyz); };
  auto transposed = [&](int l, __m256d& x, __m256d& y, __m256d& z) {
    const __m256d p0 = point(l), p1 = point(l + 1), p2 = point(l + 2), p3 = point(l + 3);
    const __m256d xz01 = _mm256_unpacklo_pd(p0, p1), y01 = _mm256_unpackhi_pd(p0, p1);
    const __m256d xz23 = _mm256_unpacklo_pd(p2, p3), y23 = _mm256_unpackhi_pd(p2, p3);
    x = _mm256_permute2f128_pd(xz01, xz23, 0x20);
    y = _mm256_permute2f128_pd(y01, y23, 0x20);
    z = _mm256_permute2f128_pd(xz01, xz23, 0x31);
  };
  V px, py, pz;
  transposed(0, px.lo, py.lo, pz.lo);
  transposed(4, px.hi, py.hi, pz.hi);
  auto coord = [&](const int32_t* axis) {
    return pick(equals(axis, 0), pick(equals(axis, 1), pz, py), px);
  };
  const V qx = sub(coord(p.kx), ld(p.ox));
  const V qy = sub(coord(p.ky), ld(p.oy));
  const V qz = sub(coord(p.kz), ld(p.oz));
  // (Masked gathers: the plain ones start from an undefined register, which GCC 12 reports
  // as used uninitialised, its bug 105593.)
  const __m256d all4 = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const V ds = {
      _mm256_mask_i32gather_pd(zero.lo, m.scalars, _mm256_castsi256_si128(dLive), all4, 8),
      _mm256_mask_i32gather_pd(zero.lo, m.scalars, _mm256_extracti128_si256(dLive, 1), all4, 8)};
  const V dx = sub(qx, mul(ld(p.sx), qz));
  const V dy = sub(qy, mul(ld(p.sy), qz));
  const V dz = mul(ld(p.sz), qz);

  const V ax = ld(p.ax), ay = ld(p.ay), az = ld(p.az), as = ld(p.as), aw = ld(p.aw);
  const V bx = ld(p.bx), by = ld(p.by), bz = ld(p.bz), bs = ld(p.bs), bw = ld(p.bw);
  const V cx = ld(p.cx), cy = ld(p.cy), cz = ld(p.cz), cs = ld(p.cs), cw = ld(p.cw);
  VM decA, decB, decC, posA, posB, posC;
  const V ca = orient(dx, dy, ax, ay, decA, posA);
  const V cb = orient(dx, dy, bx, by, decB, posB);
  const V cc = orient(dx, dy, cx, cy, decC, posC);
  VM ok = liveV & decA & decB & decC;
  // The exit face as the scalar step picks it (every sign nonzero here).
  const VM dropC = andNot(posA, posB);
  const VM neither = andNot(andNot(VM{all4, all4}, posA), posC);  // ~posA & ~posC
  const VM dropA = andNot((posA & posB) | neither, dropC);
  const I dropAI = narrow(dropA), dropCI = narrow(dropC);
  const I aId = ldi(p.aId), bId = ldi(p.bId), cId = ldi(p.cId);
  const I dropped = picki(dropAI, picki(dropCI, bId, cId), aId);
  const V wD = pick(dropA, pick(dropC, bw, cw), aw);
  const V cX = pick(dropA, pick(dropC, cc, ca), cb);
  const V cY = pick(dropA, pick(dropC, ca, cb), cc);
  auto slotA = [&](V a, V b, V c) { return pick(dropA, pick(dropC, c, a), b); };
  auto slotB = [&](V a, V b, V c) { return pick(dropA, pick(dropC, a, b), c); };
  const V nax = slotA(ax, bx, cx), nay = slotA(ay, by, cy), naz = slotA(az, bz, cz);
  const V nas = slotA(as, bs, cs);
  const V nbx = slotB(ax, bx, cx), nby = slotB(ay, by, cy), nbz = slotB(az, bz, cz);
  const V nbs = slotB(as, bs, cs);
  const I naId = picki(dropAI, picki(dropCI, cId, aId), bId);
  const I nbId = picki(dropAI, picki(dropCI, aId, bId), cId);
  const V naw = maxOf(bitXor(cY, splat(-0.0)), zero);
  const V nbw = maxOf(cX, zero);
  const V total = add(add(naw, nbw), wD);
  ok = ok & cmp<_CMP_GT_OQ>(total, zero);
  const V inv = div(splat(1.0), total);
  const V zSum = add(add(mul(naw, naz), mul(nbw, nbz)), mul(wD, dz));
  V tOut = add(ld(p.tOrigin), mul(zSum, inv));
  const V sSum = add(add(mul(naw, nas), mul(nbw, nbs)), mul(wD, ds));
  const V sOut = mul(sSum, inv);
  const V tIn = ld(p.tIn);
  const VM before = cmp<_CMP_LT_OQ>(tOut, tIn);
  const V reach = add(ld(p.slack), mul(splat(0x1p-50), tIn));
  ok = andNot(ok, before & cmp<_CMP_GT_OQ>(sub(tIn, tOut), reach));
  tOut = pick(before, tOut, tIn);
  // The exit face opposite the dropped vertex, and what lies behind it.
  I j = picki(eqi(id1, dropped), zeroI, one);
  j = picki(eqi(id2, dropped), j, two);
  j = picki(eqi(id3, dropped), j, three);
  const I code = _mm256_mask_i32gather_epi32(zeroI, next, _mm256_add_epi32(base, j), liveI, 4);
  ok = ok & widen(ltu(code, _mm256_set1_epi32(int(m.noNeighbour))));
  const I nextTet = _mm256_srli_epi32(code, 2);
  // The next tets' records, fetched while this step integrates (its loads would wait for
  // them otherwise: each step's loads depend on the last one's).
  alignas(32) uint32_t ahead[kLanes];
  _mm256_store_si256(reinterpret_cast<I*>(ahead), nextTet);
  for (uint32_t b = bits(ok); b != 0; b &= b - 1) {
    const uint32_t t = ahead[__builtin_ctz(b)];
    __builtin_prefetch(m.tets + 4 * size_t(t));
    __builtin_prefetch(m.next + 4 * size_t(t));
  }
  const I flag = _mm256_and_si256(
      _mm256_mask_i32gather_epi32(zeroI, flags, nextTet, narrow(ok), 2), _mm256_set1_epi32(0xffff));
  ok = andNot(ok, widen(nonzero(_mm256_and_si256(flag, _mm256_set1_epi32(m.flatBit)))));
  const I visible = nonzero(_mm256_and_si256(flag, _mm256_set1_epi32(m.visibleBit)));
  const I shown = nonzero(ldi(p.shown));
  const I dark = picki(shown, _mm256_add_epi32(ldi(p.dark), one), zeroI);
  const VM walkOn = widen(ltu(dark, _mm256_set1_epi32(int(m.darkSteps)))) &
                    cmp<_CMP_LT_OQ>(tOut, ld(p.regionExit));
  ok = ok & (widen(visible) | walkOn);
  // The step bound.
  const Counts steps = plusOne(ld64(p.steps));
  ok = andNot(ok, above(steps, m.stepBound));

  // Commit the lanes that stepped: remember the tet, integrate and composite the crossing.
  const I okI = narrow(ok);
  sti(p.ring[p.row], okI, u);
  p.row = (p.row + 1) % kRecent;
  const VM emitV = ok & widen(shown) & cmp<_CMP_GT_OQ>(tOut, tIn);
  const M emit = bits(emitV);
  M done = 0;
  if (emit) {
    auto put = [](double* to, V v) { _mm256_store_pd(to, v.lo), _mm256_store_pd(to + 4, v.hi); };
    put(in.tEnter, maskz(emitV, tIn));
    put(in.tExit, maskz(emitV, tOut));
    put(in.sEnter, maskz(emitV, ld(p.sIn)));
    put(in.sExit, maskz(emitV, sOut));
    m.integrate(m.context, in, emit, p.cursors, out);
    const V t = ld(p.transmittance);
    st(p.red, emitV, add(ld(p.red), mul(t, ld(out.red))));
    st(p.green, emitV, add(ld(p.green), mul(t, ld(out.green))));
    st(p.blue, emitV, add(ld(p.blue), mul(t, ld(out.blue))));
    const V tAfter = mul(t, ld(out.transmittance));
    st(p.transmittance, emitV, tAfter);
    st64(p.integrated, emitV, plusOne(ld64(p.integrated)));
    st(p.emitted, emitV, tOut);
    done = bits(emitV & cmp<_CMP_LT_OQ>(tAfter, splat(m.termination)));
  }
  st64(p.steps, ok, steps);
  st(p.ax, ok, nax), st(p.ay, ok, nay), st(p.az, ok, naz), st(p.as, ok, nas), st(p.aw, ok, naw);
  st(p.bx, ok, nbx), st(p.by, ok, nby), st(p.bz, ok, nbz), st(p.bs, ok, nbs), st(p.bw, ok, nbw);
  st(p.cx, ok, dx), st(p.cy, ok, dy), st(p.cz, ok, dz), st(p.cs, ok, ds), st(p.cw, ok, wD);
  sti(p.aId, okI, naId), sti(p.bId, okI, nbId), sti(p.cId, okI, d);
  st(p.tIn, ok, tOut), st(p.sIn, ok, sOut);
  sti(p.u, okI, nextTet);
  sti(p.g, okI, _mm256_and_si256(code, three));
  sti(p.shown, okI, _mm256_and_si256(visible, one));
  sti(p.dark, okI, dark);
  return {live & ~bits(ok), done};
}

}  // namespace

Results runAvx2(const Mesh& m, Packet* packets, uint32_t active) {
  static_assert(kPackets * kLanes <= 32, "a bit of `active` per lane");
  for (;;) {
    Results r;
    uint32_t left = 0;
    for (int k = 0; k < kPackets; ++k) {
      const M live = (active >> (kLanes * k)) & 0xffu;
      if (live == 0) continue;
      r.packet[k] = step(m, packets[k], live);
      left |= r.packet[k].redo | r.packet[k].done;
    }
    if (left != 0) return r;
  }
}

}  // namespace tet::walk_packet
