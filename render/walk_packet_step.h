// SPDX-License-Identifier: AGPL-3.0-or-later
// The walk's packet step, written once for every instruction set: internal to the kernels'
// units (render/walk_packet_avx512.cpp, render/walk_packet_avx2.cpp), each of which includes
// it after defining its primitives `O` (vector types, loads, stores, blends, compares, the
// gathers of a step) and instantiates stepWith<O>() there. Everything here has internal
// linkage (an anonymous namespace), so that each unit keeps its own copy compiled for its
// instruction set (see render/exact_kernel.h).
//
// The step is WalkSource::Walker::stepFast()'s, lane by lane, with the same operations in
// the same order (no contraction: the build's -ffp-contract=off), so that a lane's
// crossings, and its pixel, are bit for bit the scalar walk's (render/walk_packet.h says
// which steps send a lane back instead).
//
// What `O` provides: V (eight doubles), DM (a lane set over them), I (eight 32-bit lanes,
// __m256i), IM (a lane set over those); ld, splat, add, sub, mul, div, bitXor, abs, cmp<op>,
// pick, maskz, st on V; both, either, butNot, bits, fromBits, widen (IM → DM), narrow
// (DM → IM) on lane sets; ldi, sti, picki, keepWhere, zeroWhere, eqi, ltu, nonzero on I;
// Counts with ld64,
// plusOne, above, st64 for the 64-bit counters; and the step's loads: quad (a tet's four
// vertex ids, or its four face codes), vertex (the new vertex in the frame's axes, unshifted,
// and its scalar), faceAhead (a tet's byte of Mesh::faceAhead).
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "render/walk_packet.h"

namespace tet::walk_packet {
namespace {

// orient2d(dx, dy, ex, ey) of render/orient2d.h, filter only: det and, where `decided`, its
// sign (positive where `positive`). Undecided lanes go back to the scalar step, whose exact
// path decides them.
template <class O>
inline typename O::V orient(typename O::V dx, typename O::V dy, typename O::V ex,
                            typename O::V ey, typename O::DM& decided,
                            typename O::DM& positive) {
  constexpr double kEps = 0x1p-53;
  constexpr double kBound = (3.0 + 16.0 * kEps) * kEps;
  const auto l = O::mul(dx, ey), r = O::mul(dy, ex);
  const auto det = O::sub(l, r);
  const auto bound = O::mul(O::splat(kBound), O::add(O::abs(l), O::abs(r)));
  decided = O::template cmp<_CMP_GT_OQ>(O::abs(det), bound);
  positive = O::template cmp<_CMP_GT_OQ>(det, O::splat(0.0));
  return det;
}

// One step of every lane of `liveBits`: what runWith() repeats.
template <class O>
[[gnu::always_inline]] inline Result stepWith(const Mesh& m, Packet& p, uint32_t liveBits) {
  using V = typename O::V;
  using DM = typename O::DM;
  using I = __m256i;
  using IM = typename O::IM;
  const V zero = O::splat(0.0);
  const I zeroI = _mm256_setzero_si256();
  const I one = _mm256_set1_epi32(1), two = _mm256_set1_epi32(2), three = _mm256_set1_epi32(3);
  const DM live = O::fromBits(liveBits);
  const IM liveI = O::narrow(live);
  ExactIntegrator::BatchLanes in;
  ExactIntegrator::BatchResult out;

  const I u = O::ldi(p.u), g = O::ldi(p.g);
  const I base = _mm256_slli_epi32(u, 2);
  I id0, id1, id2, id3;
  O::quad(m.tets, base, liveI, id0, id1, id2, id3);
  // What lies behind each face, loaded now so that the exit face, once known, only picks
  // (these loads would wait for it otherwise, on the step's longest chain).
  I code0, code1, code2, code3;
  O::quad(m.next, base, liveI, code0, code1, code2, code3);
  const I behind = O::faceAhead(m, u, liveI);
  const I d = O::picki(O::eqi(g, three),
                       O::picki(O::eqi(g, two), O::picki(O::eqi(g, one), id0, id1), id2), id3);
  // project(d): the new vertex in the frame, and its scalar.
  V px, py, pz, ds;
  O::vertex(m, p, d, live, liveI, px, py, pz, ds);
  const V qx = O::sub(px, O::ld(p.ox));
  const V qy = O::sub(py, O::ld(p.oy));
  const V qz = O::sub(pz, O::ld(p.oz));
  const V dx = O::sub(qx, O::mul(O::ld(p.sx), qz));
  const V dy = O::sub(qy, O::mul(O::ld(p.sy), qz));
  const V dz = O::mul(O::ld(p.sz), qz);

  const V ax = O::ld(p.ax), ay = O::ld(p.ay), az = O::ld(p.az), as = O::ld(p.as), aw = O::ld(p.aw);
  const V bx = O::ld(p.bx), by = O::ld(p.by), bz = O::ld(p.bz), bs = O::ld(p.bs), bw = O::ld(p.bw);
  const V cx = O::ld(p.cx), cy = O::ld(p.cy), cz = O::ld(p.cz), cs = O::ld(p.cs), cw = O::ld(p.cw);
  DM decA, decB, decC, posA, posB, posC;
  const V ca = orient<O>(dx, dy, ax, ay, decA, posA);
  const V cb = orient<O>(dx, dy, bx, by, decB, posB);
  const V cc = orient<O>(dx, dy, cx, cy, decC, posC);
  DM ok = O::both(O::both(live, decA), O::both(decB, decC));
  // The exit face as the scalar step picks it (every sign nonzero here): drop C where
  // c_A > 0 > c_B, A where c_B > 0 > c_C (both positive, or both c_A and c_C negative).
  const DM dropC = O::butNot(posA, posB);
  const DM dropA = O::butNot(O::either(O::both(posA, posB), O::butNot(O::butNot(O::all(), posA), posC)),
                             dropC);
  const IM dropAI = O::narrow(dropA), dropCI = O::narrow(dropC);
  const I aId = O::ldi(p.aId), bId = O::ldi(p.bId), cId = O::ldi(p.cId);
  const I dropped = O::picki(dropAI, O::picki(dropCI, bId, cId), aId);
  const V wD = O::pick(dropA, O::pick(dropC, bw, cw), aw);
  const V cX = O::pick(dropA, O::pick(dropC, cc, ca), cb);
  const V cY = O::pick(dropA, O::pick(dropC, ca, cb), cc);
  auto slotA = [&](V a, V b, V c) { return O::pick(dropA, O::pick(dropC, c, a), b); };
  auto slotB = [&](V a, V b, V c) { return O::pick(dropA, O::pick(dropC, a, b), c); };
  const V nax = slotA(ax, bx, cx), nay = slotA(ay, by, cy), naz = slotA(az, bz, cz);
  const V nas = slotA(as, bs, cs);
  const V nbx = slotB(ax, bx, cx), nby = slotB(ay, by, cy), nbz = slotB(az, bz, cz);
  const V nbs = slotB(as, bs, cs);
  const I naId = O::picki(dropAI, O::picki(dropCI, cId, aId), bId);
  const I nbId = O::picki(dropAI, O::picki(dropCI, aId, bId), cId);
  // std::max(a, b) as the scalar step has it: a < b ? b : a (so max(−0, 0) is −0, and NaN
  // stays, bit for bit).
  auto maxOf = [](V a, V b) { return O::pick(O::template cmp<_CMP_LT_OQ>(a, b), a, b); };
  const V naw = maxOf(O::bitXor(cY, O::splat(-0.0)), zero);
  const V nbw = maxOf(cX, zero);
  const V total = O::add(O::add(naw, nbw), wD);
  ok = O::both(ok, O::template cmp<_CMP_GT_OQ>(total, zero));
  const V inv = O::div(O::splat(1.0), total);
  const V zSum = O::add(O::add(O::mul(naw, naz), O::mul(nbw, nbz)), O::mul(wD, dz));
  V tOut = O::add(O::ld(p.tOrigin), O::mul(zSum, inv));
  const V sSum = O::add(O::add(O::mul(naw, nas), O::mul(nbw, nbs)), O::mul(wD, ds));
  const V sOut = O::mul(sSum, inv);
  const V tIn = O::ld(p.tIn);
  const DM before = O::template cmp<_CMP_LT_OQ>(tOut, tIn);
  const V reach = O::add(O::ld(p.slack), O::mul(O::splat(0x1p-50), tIn));
  ok = O::butNot(ok, O::both(before, O::template cmp<_CMP_GT_OQ>(O::sub(tIn, tOut), reach)));
  tOut = O::pick(before, tOut, tIn);
  // The exit face opposite the dropped vertex, and what lies behind it.
  const IM exit1 = O::eqi(id1, dropped), exit2 = O::eqi(id2, dropped);
  const IM exit3 = O::eqi(id3, dropped);
  I j = O::picki(exit1, zeroI, one);
  j = O::picki(exit2, j, two);
  j = O::picki(exit3, j, three);
  const I code = O::picki(exit3, O::picki(exit2, O::picki(exit1, code0, code1), code2), code3);
  const I behindJ = _mm256_srlv_epi32(behind, j);
  ok = O::butNot(ok, O::widen(O::nonzero(_mm256_and_si256(behindJ, _mm256_set1_epi32(16)))));
  const I nextTet = _mm256_srli_epi32(code, 2);
  // The next tets' records, fetched while this step integrates (its loads would wait for
  // them otherwise: each step's loads depend on the last one's). Every lane's, tet 0 for
  // the lanes that do not step: no loop over the lanes, whose branch mispredicts.
  const I aheadTet = O::keepWhere(O::narrow(ok), nextTet);
  const __m128i lowHalf = _mm256_castsi256_si128(aheadTet);
  const __m128i highHalf = _mm256_extracti128_si256(aheadTet, 1);
  auto fetch = [&](uint32_t t) {
    __builtin_prefetch(m.tets + 4 * size_t(t));
    __builtin_prefetch(m.next + 4 * size_t(t));
  };
  fetch(uint32_t(_mm_cvtsi128_si32(lowHalf))), fetch(uint32_t(_mm_extract_epi32(lowHalf, 1)));
  fetch(uint32_t(_mm_extract_epi32(lowHalf, 2))), fetch(uint32_t(_mm_extract_epi32(lowHalf, 3)));
  fetch(uint32_t(_mm_cvtsi128_si32(highHalf))), fetch(uint32_t(_mm_extract_epi32(highHalf, 1)));
  fetch(uint32_t(_mm_extract_epi32(highHalf, 2))), fetch(uint32_t(_mm_extract_epi32(highHalf, 3)));
  const IM visible = O::nonzero(_mm256_and_si256(behindJ, one));
  const IM shown = O::nonzero(O::ldi(p.shown));
  const I dark = O::zeroWhere(shown, _mm256_add_epi32(O::ldi(p.dark), one));
  const DM walkOn = O::both(O::widen(O::ltu(dark, _mm256_set1_epi32(int(m.darkSteps)))),
                            O::template cmp<_CMP_LT_OQ>(tOut, O::ld(p.regionExit)));
  ok = O::both(ok, O::either(O::widen(visible), walkOn));
  // The step bound.
  const auto steps = O::plusOne(O::ld64(p.steps));
  ok = O::butNot(ok, O::above(steps, m.stepBound));

  // Commit the lanes that stepped: remember the tet, integrate and composite the crossing.
  const IM okI = O::narrow(ok);
  O::sti(p.ring[p.row], okI, u);
  p.row = (p.row + 1) % kRecent;
  const DM emitV = O::both(O::both(ok, O::widen(shown)), O::template cmp<_CMP_GT_OQ>(tOut, tIn));
  const uint32_t emit = O::bits(emitV);
  // The crossings' ends, then the lanes' new state, stored before the integrator's call:
  // what the call does not need is not kept in registers across it (it may read the
  // packet, so nothing moves across it).
  if (emit) {
    O::put(in.tEnter, O::maskz(emitV, tIn));
    O::put(in.tExit, O::maskz(emitV, tOut));
    O::put(in.sEnter, O::maskz(emitV, O::ld(p.sIn)));
    O::put(in.sExit, O::maskz(emitV, sOut));
  }
  O::st64(p.steps, ok, steps);
  O::st(p.ax, ok, nax), O::st(p.ay, ok, nay), O::st(p.az, ok, naz), O::st(p.as, ok, nas);
  O::st(p.aw, ok, naw);
  O::st(p.bx, ok, nbx), O::st(p.by, ok, nby), O::st(p.bz, ok, nbz), O::st(p.bs, ok, nbs);
  O::st(p.bw, ok, nbw);
  O::st(p.cx, ok, dx), O::st(p.cy, ok, dy), O::st(p.cz, ok, dz), O::st(p.cs, ok, ds);
  O::st(p.cw, ok, wD);
  O::sti(p.aId, okI, naId), O::sti(p.bId, okI, nbId), O::sti(p.cId, okI, d);
  O::st(p.tIn, ok, tOut), O::st(p.sIn, ok, sOut);
  O::sti(p.u, okI, nextTet);
  O::sti(p.g, okI, _mm256_and_si256(code, three));
  O::sti(p.shown, okI, O::keepWhere(visible, one));
  O::sti(p.dark, okI, dark);
  uint32_t done = 0;
  if (emit) {
    m.integrate(m.context, in, emit, p.cursors, out);
    const V t = O::ld(p.transmittance);
    O::st(p.red, emitV, O::add(O::ld(p.red), O::mul(t, O::ld(out.red))));
    O::st(p.green, emitV, O::add(O::ld(p.green), O::mul(t, O::ld(out.green))));
    O::st(p.blue, emitV, O::add(O::ld(p.blue), O::mul(t, O::ld(out.blue))));
    const V tAfter = O::mul(t, O::ld(out.transmittance));
    O::st(p.transmittance, emitV, tAfter);
    O::st64(p.integrated, emitV, O::plusOne(O::ld64(p.integrated)));
    O::st(p.emitted, emitV, O::ld(in.tExit));
    done = O::bits(O::both(emitV, O::template cmp<_CMP_LT_OQ>(tAfter, O::splat(m.termination))));
  }
  return {liveBits & ~O::bits(ok), done};
}

// Steps every lane of `active` in the packets in turn until a lane of any leaves its
// packet (walk_packet::run()'s contract).
template <class O>
inline Results runWith(const Mesh& m, Packet* packets, uint32_t active) {
  static_assert(kPackets * kLanes <= 32, "a bit of `active` per lane");
  for (;;) {
    Results r;
    uint32_t left = 0;
    for (int k = 0; k < kPackets; ++k) {
      const uint32_t live = (active >> (kLanes * k)) & 0xffu;
      if (live == 0) continue;
      r.packet[k] = stepWith<O>(m, packets[k], live);
      left |= r.packet[k].redo | r.packet[k].done;
    }
    if (left != 0) return r;
  }
}

}  // namespace
}  // namespace tet::walk_packet
