// SPDX-License-Identifier: AGPL-3.0-or-later
// The walk's packet kernel for AVX-512 (render/walk_packet.h): eight rays' fast steps in one
// pass of vector instructions, their crossings integrated by the integrator's batch call
// (Mesh::integrate) and composited here. Built with -mavx512f -mavx512dq -mavx512vl (render/CMakeLists.txt) and
// called only where the CPU has them. Each operation is the scalar step's own, in its order
// (WalkSource::Walker::stepFast, orient2d), on doubles, so that every lane gives the scalar
// walk's bits; what the scalar step would decide another way sends the lane back to it.
#include <immintrin.h>

#include <cstddef>

#include "render/walk_packet.h"

namespace tet::walk_packet {

static_assert(sizeof(Segment) == 40 && offsetof(Segment, tEnter) == 8,
              "the segment scatters below assume this layout");
static_assert(sizeof(SegmentRadiance) == 32, "the radiance gathers below assume this layout");

namespace {

using V = __m512d;
using I = __m256i;
using M = __mmask8;

inline V ld(const double* p) { return _mm512_loadu_pd(p); }
inline I ldi(const uint32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
inline I ldi(const int32_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
inline void st(double* p, M m, V v) { _mm512_mask_storeu_pd(p, m, v); }
inline void sti(uint32_t* p, M m, I v) { _mm256_mask_storeu_epi32(p, m, v); }
// Selects b where m is set, else a.
inline V pick(M m, V a, V b) { return _mm512_mask_blend_pd(m, a, b); }
inline I picki(M m, I a, I b) { return _mm256_mask_blend_epi32(m, a, b); }
// std::max(a, b) as the scalar step has it: a < b ? b : a (so max(−0, 0) is −0, and NaN
// stays, bit for bit).
inline V maxOf(V a, V b) { return pick(_mm512_cmp_pd_mask(a, b, _CMP_LT_OQ), a, b); }

// orient2d(dx, dy, ex, ey) of render/orient2d.h, filter only: det and, where `decided`, its
// sign (positive where `positive`). Undecided lanes go back to the scalar step, whose exact
// path decides them.
inline V orient(V dx, V dy, V ex, V ey, M& decided, M& positive) {
  constexpr double kEps = 0x1p-53;
  constexpr double kBound = (3.0 + 16.0 * kEps) * kEps;
  const V l = _mm512_mul_pd(dx, ey), r = _mm512_mul_pd(dy, ex);
  const V det = _mm512_sub_pd(l, r);
  const V bound =
      _mm512_mul_pd(_mm512_set1_pd(kBound), _mm512_add_pd(_mm512_abs_pd(l), _mm512_abs_pd(r)));
  decided = _mm512_cmp_pd_mask(_mm512_abs_pd(det), bound, _CMP_GT_OQ);
  positive = _mm512_cmp_pd_mask(det, _mm512_setzero_pd(), _CMP_GT_OQ);
  return det;
}

// One step of every lane of `live`: what run() repeats.
[[gnu::always_inline]] inline Result step(const Mesh& m, Packet& p, M live) {
  const V zero = _mm512_setzero_pd();
  const I zeroI = _mm256_setzero_si256();
  const I one = _mm256_set1_epi32(1), two = _mm256_set1_epi32(2), three = _mm256_set1_epi32(3);
  const int* tets = reinterpret_cast<const int*>(m.tets);
  const int* next = reinterpret_cast<const int*>(m.next);
  const int* flags = reinterpret_cast<const int*>(m.flags);
  const V signBit = _mm512_set1_pd(-0.0);
  ExactIntegrator::BatchLanes in;
  ExactIntegrator::BatchResult out;
  {
    const I u = ldi(p.u), g = ldi(p.g);
    const I base = _mm256_slli_epi32(u, 2);
    // The tet's four ids in two 64-bit gathers (ids 0 and 1, ids 2 and 3 of each lane).
    const I pair = _mm256_slli_epi32(u, 1);
    const __m512i zero64 = _mm512_setzero_si512();
    const __m512i low = _mm512_mask_i32gather_epi64(zero64, live, pair, tets, 8);
    const __m512i high = _mm512_mask_i32gather_epi64(zero64, live, _mm256_add_epi32(pair, one), tets, 8);
    // (Masked forms: the unmasked ones start from an undefined register, which GCC 12
    // reports as used uninitialised, its bug 105593.)
    const M all = M(0xff);
    auto lower = [&](__m512i v) { return _mm512_maskz_cvtepi64_epi32(all, v); };
    auto upper = [&](__m512i v) { return lower(_mm512_maskz_srli_epi64(all, v, 32)); };
    const I id0 = lower(low), id1 = upper(low), id2 = lower(high), id3 = upper(high);
    const I d = picki(_mm256_cmpeq_epi32_mask(g, three),
                      picki(_mm256_cmpeq_epi32_mask(g, two),
                            picki(_mm256_cmpeq_epi32_mask(g, one), id0, id1), id2),
                      id3);
    // project(d): the new vertex in the frame, and its scalar.
    const I at = _mm256_add_epi32(_mm256_slli_epi32(d, 1), d);
    auto coord = [&](const int32_t* axis) {
      return _mm512_mask_i32gather_pd(zero, live, _mm256_add_epi32(at, ldi(axis)), m.positions, 8);
    };
    const V qx = _mm512_sub_pd(coord(p.kx), ld(p.ox));
    const V qy = _mm512_sub_pd(coord(p.ky), ld(p.oy));
    const V qz = _mm512_sub_pd(coord(p.kz), ld(p.oz));
    const V ds = _mm512_mask_i32gather_pd(zero, live, d, m.scalars, 8);
    const V dx = _mm512_sub_pd(qx, _mm512_mul_pd(ld(p.sx), qz));
    const V dy = _mm512_sub_pd(qy, _mm512_mul_pd(ld(p.sy), qz));
    const V dz = _mm512_mul_pd(ld(p.sz), qz);

    const V ax = ld(p.ax), ay = ld(p.ay), az = ld(p.az), as = ld(p.as), aw = ld(p.aw);
    const V bx = ld(p.bx), by = ld(p.by), bz = ld(p.bz), bs = ld(p.bs), bw = ld(p.bw);
    const V cx = ld(p.cx), cy = ld(p.cy), cz = ld(p.cz), cs = ld(p.cs), cw = ld(p.cw);
    M decA, decB, decC, posA, posB, posC;
    const V ca = orient(dx, dy, ax, ay, decA, posA);
    const V cb = orient(dx, dy, bx, by, decB, posB);
    const V cc = orient(dx, dy, cx, cy, decC, posC);
    M ok = live & decA & decB & decC;
    // The exit face as the scalar step picks it (every sign nonzero here).
    const M dropC = posA & M(~posB);
    const M dropA = M(~dropC) & ((posA & posB) | (M(~posA) & M(~posC)));
    const I aId = ldi(p.aId), bId = ldi(p.bId), cId = ldi(p.cId);
    const I dropped = picki(dropA, picki(dropC, bId, cId), aId);
    const V wD = pick(dropA, pick(dropC, bw, cw), aw);
    const V cX = pick(dropA, pick(dropC, cc, ca), cb);
    const V cY = pick(dropA, pick(dropC, ca, cb), cc);
    auto slotA = [&](V a, V b, V c) { return pick(dropA, pick(dropC, c, a), b); };
    auto slotB = [&](V a, V b, V c) { return pick(dropA, pick(dropC, a, b), c); };
    const V nax = slotA(ax, bx, cx), nay = slotA(ay, by, cy), naz = slotA(az, bz, cz);
    const V nas = slotA(as, bs, cs);
    const V nbx = slotB(ax, bx, cx), nby = slotB(ay, by, cy), nbz = slotB(az, bz, cz);
    const V nbs = slotB(as, bs, cs);
    const I naId = picki(dropA, picki(dropC, cId, aId), bId);
    const I nbId = picki(dropA, picki(dropC, aId, bId), cId);
    const V naw = maxOf(_mm512_xor_pd(cY, signBit), zero);
    const V nbw = maxOf(cX, zero);
    const V total = _mm512_add_pd(_mm512_add_pd(naw, nbw), wD);
    ok &= _mm512_cmp_pd_mask(total, zero, _CMP_GT_OQ);
    const V inv = _mm512_div_pd(_mm512_set1_pd(1.0), total);
    const V zSum = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(naw, naz), _mm512_mul_pd(nbw, nbz)),
                                 _mm512_mul_pd(wD, dz));
    V tOut = _mm512_add_pd(ld(p.tOrigin), _mm512_mul_pd(zSum, inv));
    const V sSum = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(naw, nas), _mm512_mul_pd(nbw, nbs)),
                                 _mm512_mul_pd(wD, ds));
    const V sOut = _mm512_mul_pd(sSum, inv);
    const V tIn = ld(p.tIn);
    const M before = _mm512_cmp_pd_mask(tOut, tIn, _CMP_LT_OQ);
    const V reach = _mm512_add_pd(ld(p.slack), _mm512_mul_pd(_mm512_set1_pd(0x1p-50), tIn));
    ok &= M(~(before & _mm512_cmp_pd_mask(_mm512_sub_pd(tIn, tOut), reach, _CMP_GT_OQ)));
    tOut = pick(before, tOut, tIn);
    // The exit face opposite the dropped vertex, and what lies behind it.
    I j = picki(_mm256_cmpeq_epi32_mask(id1, dropped), zeroI, one);
    j = picki(_mm256_cmpeq_epi32_mask(id2, dropped), j, two);
    j = picki(_mm256_cmpeq_epi32_mask(id3, dropped), j, three);
    const I code = _mm256_mmask_i32gather_epi32(zeroI, live, _mm256_add_epi32(base, j), next, 4);
    const M behind = _mm256_cmplt_epu32_mask(code, _mm256_set1_epi32(int(m.noNeighbour)));
    ok &= behind;
    const I nextTet = _mm256_srli_epi32(code, 2);
    // The next tets' records, fetched while this step integrates (its gathers would wait
    // for them otherwise: each step's loads depend on the last one's).
    alignas(32) uint32_t ahead[kLanes];
    _mm256_store_si256(reinterpret_cast<__m256i*>(ahead), nextTet);
    for (uint32_t bits = uint32_t(ok); bits != 0; bits &= bits - 1) {
      const uint32_t t = ahead[__builtin_ctz(bits)];
      __builtin_prefetch(m.tets + 4 * size_t(t));
      __builtin_prefetch(m.next + 4 * size_t(t));
    }
    const I flag = _mm256_and_si256(
        _mm256_mmask_i32gather_epi32(zeroI, ok, nextTet, flags, 2), _mm256_set1_epi32(0xffff));
    ok &= _mm256_testn_epi32_mask(flag, _mm256_set1_epi32(m.flatBit));
    const M visible = _mm256_test_epi32_mask(flag, _mm256_set1_epi32(m.visibleBit));
    const M shown = _mm256_test_epi32_mask(ldi(p.shown), ldi(p.shown));
    const I dark = picki(shown, _mm256_add_epi32(ldi(p.dark), one), zeroI);
    const M walkOn = _mm256_cmplt_epu32_mask(dark, _mm256_set1_epi32(int(m.darkSteps))) &
                     _mm512_cmp_pd_mask(tOut, ld(p.regionExit), _CMP_LT_OQ);
    ok &= visible | walkOn;
    // The step bound.
    const __m512i steps = _mm512_add_epi64(_mm512_loadu_si512(p.steps), _mm512_set1_epi64(1));
    ok &= _mm512_cmple_epu64_mask(steps, _mm512_set1_epi64(int64_t(m.stepBound)));

    // Commit the lanes that stepped: remember the tet, integrate and composite the crossing.
    sti(p.ring[p.row], ok, u);
    p.row = (p.row + 1) % kRecent;
    const M emit = ok & shown & _mm512_cmp_pd_mask(tOut, tIn, _CMP_GT_OQ);
    M done = 0;
    if (emit) {
      _mm512_store_pd(in.tEnter, _mm512_maskz_mov_pd(emit, tIn));
      _mm512_store_pd(in.tExit, _mm512_maskz_mov_pd(emit, tOut));
      _mm512_store_pd(in.sEnter, _mm512_maskz_mov_pd(emit, ld(p.sIn)));
      _mm512_store_pd(in.sExit, _mm512_maskz_mov_pd(emit, sOut));
      m.integrate(m.context, in, uint32_t(emit), p.cursors, out);
      const V t = ld(p.transmittance);
      st(p.red, emit, _mm512_add_pd(ld(p.red), _mm512_mul_pd(t, ld(out.red))));
      st(p.green, emit, _mm512_add_pd(ld(p.green), _mm512_mul_pd(t, ld(out.green))));
      st(p.blue, emit, _mm512_add_pd(ld(p.blue), _mm512_mul_pd(t, ld(out.blue))));
      const V tAfter = _mm512_mul_pd(t, ld(out.transmittance));
      st(p.transmittance, emit, tAfter);
      _mm512_mask_storeu_epi64(p.integrated, emit,
                               _mm512_add_epi64(_mm512_loadu_si512(p.integrated),
                                                _mm512_set1_epi64(1)));
      st(p.emitted, emit, tOut);
      done = emit & _mm512_cmp_pd_mask(tAfter, _mm512_set1_pd(m.termination), _CMP_LT_OQ);
    }
    _mm512_mask_storeu_epi64(p.steps, ok, steps);
    st(p.ax, ok, nax), st(p.ay, ok, nay), st(p.az, ok, naz), st(p.as, ok, nas), st(p.aw, ok, naw);
    st(p.bx, ok, nbx), st(p.by, ok, nby), st(p.bz, ok, nbz), st(p.bs, ok, nbs), st(p.bw, ok, nbw);
    st(p.cx, ok, dx), st(p.cy, ok, dy), st(p.cz, ok, dz), st(p.cs, ok, ds), st(p.cw, ok, wD);
    sti(p.aId, ok, naId), sti(p.bId, ok, nbId), sti(p.cId, ok, d);
    st(p.tIn, ok, tOut), st(p.sIn, ok, sOut);
    sti(p.u, ok, nextTet);
    sti(p.g, ok, _mm256_and_si256(code, three));
    sti(p.shown, ok, _mm256_maskz_mov_epi32(visible, one));
    sti(p.dark, ok, dark);
    const uint32_t redo = uint32_t(live & M(~ok));
    return {redo, uint32_t(done)};
  }
}

}  // namespace

Results run(const Mesh& m, Packet* packets, uint32_t active) {
  static_assert(kPackets * kLanes <= 32, "a bit of `active` per lane");
  for (;;) {
    Results r;
    uint32_t left = 0;
    for (int k = 0; k < kPackets; ++k) {
      const M live = M(active >> (kLanes * k));
      if (live == 0) continue;
      r.packet[k] = step(m, packets[k], live);
      left |= r.packet[k].redo | r.packet[k].done;
    }
    if (left != 0) return r;
  }
}

}  // namespace tet::walk_packet
