// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <vector>

#include "mesh/bounds.h"
#include "mesh/kd_partition.h"
#include "render/image.h"

namespace tet::mpi {

/// The MPI library's lifetime for this process: MPI_Init in the constructor,
/// MPI_Finalize in the destructor. The only code of tetrender that includes <mpi.h> is
/// parallel/mpi_comm.cpp; everything here works on MPI_COMM_WORLD.
///
/// In between, a watchdog thread looks every 100 ms at the other ranks on this machine
/// (their process ids, exchanged at the start): when one has died (killed, crashed), the
/// lowest surviving rank here prints one line naming it, "tetrender-mpi: rank R: lost
/// (process P ended while the job ran)", and every rank here exits with status 1 at once,
/// rather than wait in a collective call for a rank that is gone. It also wakes at once on
/// SIGTERM, which is how mpirun stops the other ranks within milliseconds of one dying, so
/// that the line is still printed before they go. Ranks on other machines are not watched;
/// mpirun stops the job when one of them dies.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  int rank() const { return m_rank; }
  int size() const { return m_size; }
  /// How many ranks share this machine (MPI_COMM_TYPE_SHARED), to divide its cores.
  int localSize() const { return m_localSize; }

 private:
  struct Watchdog;
  int m_rank = 0;
  int m_size = 1;
  int m_localSize = 1;
  std::unique_ptr<Watchdog> m_watchdog;
};

/// Collective: every rank says whether its last phase failed (`error` non-empty). When any
/// did, every rank throws std::runtime_error with the message of the lowest failing rank,
/// "rank R: message", so all of them stop together with one message and none waits in a
/// later collective call (no hang).
void agreeOnErrors(const std::string& error);

/// The extent of a mesh spread over the ranks.
struct GlobalExtent {
  Bounds bounds;
  double scalarMin = 0.0;
  double scalarMax = 0.0;
  uint64_t tets = 0;
  uint64_t vertices = 0;
};
/// Collective: bounds, finite scalar range and counts of the union of the ranks' meshes (a
/// rank with an empty mesh contributes nothing).
GlobalExtent globalExtent(const TetMesh& local);

/// Collective: the concatenation, in rank order, of every rank's points.
std::vector<glm::dvec3> allGather(const std::vector<glm::dvec3>& local);

/// Collective (MPI_Alltoallv): sends outgoing[r] to rank r (indexed: positions, scalars,
/// tets) and returns this rank's own mesh merged with everything the others sent, the
/// vertices that arrive from several sides welded (mergeMeshes). outgoing.size() must equal
/// size(); its meshes are emptied on the way. `bytesSent` gets the bytes this rank sent to
/// other ranks.
TetMesh exchange(std::vector<TetMesh>& outgoing, uint64_t& bytesSent);

/// How partial images are combined.
enum class CompositeMethod {
  kReduce,  ///< MPI_Reduce with a non-commutative "over" on ranks ordered by visibility
  kGather,  ///< MPI_Gather of every image to rank 0, which composites them in order
};

/// Collective: composites every rank's premultiplied image front to back, rank `order[0]`
/// frontmost, and returns the result on rank 0 (an empty Image on the others). Every rank
/// passes the same `order` (a permutation of 0 … size()−1) and images of one size.
/// `bytesSent` gets the bytes this rank sent.
Image composite(const Image& local, const std::vector<int>& order, CompositeMethod method,
                uint64_t& bytesSent);

/// Collective: returns once every rank has called it (MPI_Barrier), so that the phase timed
/// next does not include waiting for the slowest rank of the last one.
void barrier();

/// Collective: every rank's text, in rank order, on rank 0 (empty on the others).
std::vector<std::string> gatherText(const std::string& local);

}  // namespace tet::mpi
