// SPDX-License-Identifier: AGPL-3.0-or-later
// The walk's fast step for eight rays at once (AVX-512 or AVX2), internal to
// render/walk_source.cpp and the kernels' units, render/walk_packet_avx512.cpp and
// render/walk_packet_avx2.cpp. Plain data only: each kernel's unit is compiled for its
// instruction set, so it must not share an inline function with the rest of the build (the
// linker could keep its AVX-512 copy for everyone; see render/exact_kernel.h).
//
// Both kernels take one step, written once (render/walk_packet_step.h) over each unit's
// primitives: exactly the scalar step of WalkSource::Walker::stepFast(), lane by lane,
// with the same operations in the same order (no contraction: the build's -ffp-contract=off),
// so that a lane's crossings, and its pixel, are bit for bit those of the scalar walk. A
// lane leaves the packet, its state as before the step, whenever that step is anything but
// the common case: a sign the floating-point filter cannot decide, a vertex on a slot, a
// flipped or flat projection, the end of a run (no tet ahead, a flat one, or too long a gap),
// the step bound. The scalar walk then takes that step and goes on from there.
#pragma once

#include <cstddef>
#include <cstdint>

#include "render/exact_integrator.h"

namespace tet::walk_packet {

constexpr int kLanes = 8;
/// The walk's ring of recently taken tets (WalkSource::Walker::kRecent entries).
constexpr uint32_t kRecent = 64;

/// The mesh and the look, as the kernel reads them.
struct Mesh {
  const uint32_t* tets = nullptr;       ///< 4 vertex ids per (local) tet
  const uint32_t* next = nullptr;       ///< 4 face codes per tet (neighbour << 2 | its face)
  const double* positions = nullptr;    ///< 3 per vertex
  const double* scalars = nullptr;      ///< 1 per vertex
  /// Per tet, what lies behind each face f: bit f, a visible tet; bit 4 + f, no tet to
  /// step into (a boundary or non-manifold face; or a flat tet, as the scalar step has it,
  /// though the walk's mesh pairs no face of one). Readable three bytes past the last.
  const uint8_t* faceAhead = nullptr;
  const uint32_t* meshTet = nullptr;    ///< local → mesh tet; null: the same
  uint32_t darkSteps = 0;               ///< invisible tets walked through before a query
  uint64_t stepBound = 0;
  /// Integrates one step's crossings, for any integrator, in ExactIntegrator's batch form by
  /// field: the lanes set in `lanes` (the others' results are not read), lane i from and
  /// into its cursor, the i-th of an array of the integrator's cursor type at `cursors`
  /// (Packet::cursors). Lane i's results are bit for bit those of the scalar walk's
  /// Compositor::add() for that crossing. Defined with the rest of the walk, in a unit of
  /// the baseline target; `context` is what it reads (the integrator and its tables).
  using Integrate = void (*)(const void* context, const ExactIntegrator::BatchLanes& in,
                             uint32_t lanes, void* cursors, ExactIntegrator::BatchResult& out);
  Integrate integrate = nullptr;
  const void* context = nullptr;
  double termination = 0.0;
};

/// Room for one lane's integrator cursor (ExactCursor, SamplingIntegrator::Cursor, or none).
constexpr size_t kCursorBytes = 8;

/// Eight rays' walk and compositing state, a field per array, lane i at index i.
struct alignas(64) Packet {
  // The entry face's slots A, B, C (frame x, y, z, scalar, weight; vertex id).
  double ax[kLanes], ay[kLanes], az[kLanes], as[kLanes], aw[kLanes];
  double bx[kLanes], by[kLanes], bz[kLanes], bs[kLanes], bw[kLanes];
  double cx[kLanes], cy[kLanes], cz[kLanes], cs[kLanes], cw[kLanes];
  uint32_t aId[kLanes], bId[kLanes], cId[kLanes];
  uint32_t u[kLanes], g[kLanes];  ///< the tet entered, through its face opposite vertex g
  uint32_t dark[kLanes];          ///< invisible tets walked since the last visible one
  uint32_t shown[kLanes];         ///< 1: tet u is visible (0: walked through)
  double tIn[kLanes], sIn[kLanes];
  // The ray's shear frame.
  int32_t kx[kLanes], ky[kLanes], kz[kLanes];
  double sx[kLanes], sy[kLanes], sz[kLanes], ox[kLanes], oy[kLanes], oz[kLanes];
  double tOrigin[kLanes], slack[kLanes], regionExit[kLanes];
  // The walker's bookkeeping.
  uint64_t steps[kLanes];
  double emitted[kLanes];
  /// The tets taken, a row per step: lane i wrote its tet into ring[row][i] at each step it
  /// took since it joined, and row moved on (mod kRecent) after every step.
  uint32_t ring[kRecent][kLanes];
  uint32_t row;
  // The compositor: C (premultiplied), T, the integrator's cursors, counts.
  double red[kLanes], green[kLanes], blue[kLanes], transmittance[kLanes];
  /// The lanes' cursors as an array of the integrator's cursor type (Mesh::integrate).
  alignas(8) unsigned char cursors[kLanes * kCursorBytes];
  uint64_t integrated[kLanes];
};

struct Result {
  uint32_t redo = 0;  ///< lanes to step by the scalar walk, their state as before the step
  uint32_t done = 0;  ///< lanes whose ray turned opaque (T < termination)
};

/// Packets stepped in turn by run(): while one packet's gathers wait for memory, the others'
/// arithmetic runs. Measured on wave_64 (trace_bench, interleaved, ns per crossing per core,
/// under load): one packet 37–43, two 34–35 (and 40–43 in another run), four 42–44 against
/// two's 40–43. Past two, a step is bound by its instructions, not by waiting for memory
/// (the next tets are prefetched), and more lanes in flight only lengthen a tile's tail.
constexpr int kPackets = 2;
struct Results {
  Result packet[kPackets];
};
/// Steps every lane of `active` (8 bits per packet, packet k's lanes at bits 8k … 8k + 7) in
/// packets[0 … kPackets − 1], the packets in turn, until a lane of any leaves its packet.
/// Needs an AVX-512 CPU (supported()).
Results run(const Mesh& mesh, Packet* packets, uint32_t active);
/// The same steps, bit for bit, by AVX2 (render/walk_packet_avx2.cpp): for CPUs without
/// AVX-512. Needs an AVX2 CPU (supportedAvx2()).
Results runAvx2(const Mesh& mesh, Packet* packets, uint32_t active);

/// Whether this build has the kernel and this CPU (and OS) can run it: AVX-512, AVX2.
bool supported();
bool supportedAvx2();

}  // namespace tet::walk_packet
