// SPDX-License-Identifier: AGPL-3.0-or-later
// Every MPI call of tetrender: Open MPI (Debian libopenmpi-dev) behind this one file.
#include "parallel/mpi_comm.h"

#include <fcntl.h>
#include <mpi.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <csignal>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <thread>

#include "render/image_composite.h"

namespace tet::mpi {
namespace {

int worldRank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int worldSize() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

int checkedCount(uint64_t count, const char* what) {
  if (count > uint64_t(std::numeric_limits<int>::max()))
    throw std::runtime_error(std::string(what) + ": " + std::to_string(count) +
                             " items exceed MPI's int count");
  return int(count);
}

// A committed MPI datatype of `n` contiguous doubles or floats, freed on scope exit.
struct Contiguous {
  MPI_Datatype type = MPI_DATATYPE_NULL;
  Contiguous(int n, MPI_Datatype base) {
    MPI_Type_contiguous(n, base, &type);
    MPI_Type_commit(&type);
  }
  ~Contiguous() { MPI_Type_free(&type); }
};

// MPI user operation: inout ← in over inout. MPI applies a non-commutative operation in
// rank order, `in` holding the lower ranks' (front) partial result (MPI 4.0 §6.9.5).
void overOperation(void* in, void* inout, int* len, MPI_Datatype*) {
  compositeOverPixels(static_cast<const float*>(in), static_cast<float*>(inout), size_t(*len));
}

// SIGTERM (mpirun's own stop of the job when a rank dies, or a user's) wakes the watchdog
// through this pipe (write() is async-signal-safe), so that it can still say which rank was
// lost before mpirun's SIGKILL: mpirun notices a dead rank within milliseconds, the
// watchdog's look every 100 ms would often come too late.
int g_wakePipe[2] = {-1, -1};
volatile std::sig_atomic_t g_terminated = 0;

void onTerminate(int) {
  g_terminated = 1;
  const char byte = 1;
  [[maybe_unused]] const ssize_t n = ::write(g_wakePipe[1], &byte, 1);
}

// Whether process `pid` has ended: gone, or a zombie that mpirun has not reaped yet.
bool processEnded(int pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return true;
  const size_t paren = text.rfind(')');
  return paren == std::string::npos || paren + 2 >= text.size() || text[paren + 2] == 'Z' ||
         text[paren + 2] == 'X';
}

}  // namespace

struct Session::Watchdog {
  std::vector<int> ranks, pids;  ///< the ranks on this machine and their processes
  int self = 0;
  std::atomic<bool> stopping = false;
  std::thread thread;

  // Every 100 ms, and at once when SIGTERM or the session's end writes to the pipe.
  void watch() {
    pollfd wake{g_wakePipe[0], POLLIN, 0};
    for (;;) {
      if (::poll(&wake, 1, 100) > 0) {
        char drain[16];
        while (::read(g_wakePipe[0], drain, sizeof drain) > 0) {
        }
      }
      if (stopping.load()) return;
      for (size_t i = 0; i < ranks.size(); ++i)
        if (ranks[i] != self && processEnded(pids[i])) lost(i);
      if (g_terminated) ::_exit(128 + SIGTERM);  // stopped, and no rank here was lost
    }
  }

  // The lowest rank here still alive says which one was lost, and stays half a second, so that
  // the others (they look every 100 ms) see it alive and keep silent; every rank here leaves
  // with status 1 (_exit: MPI_Finalize would wait for the lost rank).
  [[noreturn]] void lost(size_t which) {
    int speaker = self;
    for (size_t i = 0; i < ranks.size(); ++i)
      if (!processEnded(pids[i])) speaker = std::min(speaker, ranks[i]);
    if (speaker == self) {
      const std::string line = "tetrender-mpi: rank " + std::to_string(ranks[which]) +
                               ": lost (process " + std::to_string(pids[which]) +
                               " ended while the job ran)\n";
      [[maybe_unused]] const ssize_t n = ::write(2, line.data(), line.size());
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    ::_exit(1);
  }
};

Session::Session(int& argc, char**& argv) {
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &m_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &m_size);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, m_rank, MPI_INFO_NULL, &local);
  MPI_Comm_size(local, &m_localSize);
  m_watchdog = std::make_unique<Watchdog>();
  m_watchdog->self = m_rank;
  m_watchdog->ranks.resize(size_t(m_localSize));
  m_watchdog->pids.resize(size_t(m_localSize));
  int pid = int(::getpid());
  MPI_Allgather(&m_rank, 1, MPI_INT, m_watchdog->ranks.data(), 1, MPI_INT, local);
  MPI_Allgather(&pid, 1, MPI_INT, m_watchdog->pids.data(), 1, MPI_INT, local);
  MPI_Comm_free(&local);
  if (::pipe2(g_wakePipe, O_CLOEXEC | O_NONBLOCK) != 0)
    throw std::runtime_error("tetrender-mpi: cannot create the watchdog's pipe");
  struct sigaction action {};
  action.sa_handler = onTerminate;
  action.sa_flags = SA_RESTART;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGTERM, &action, nullptr);
  m_watchdog->thread = std::thread([w = m_watchdog.get()] { w->watch(); });
}

Session::~Session() {
  // Stopped before MPI_Finalize: a rank that has finished and exited is not lost.
  m_watchdog->stopping = true;
  const char byte = 0;
  [[maybe_unused]] const ssize_t n = ::write(g_wakePipe[1], &byte, 1);
  m_watchdog->thread.join();
  MPI_Finalize();
}

void agreeOnErrors(const std::string& error) {
  const int size = worldSize(), rank = worldRank();
  int mine = error.empty() ? size : rank, first = size;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == size) return;
  // The first failing rank's message goes to every rank: length, then the text.
  std::string text = rank == first ? error : std::string();
  int length = int(std::min<size_t>(text.size(), 4096));
  MPI_Bcast(&length, 1, MPI_INT, first, MPI_COMM_WORLD);
  text.resize(size_t(length));
  MPI_Bcast(text.data(), length, MPI_CHAR, first, MPI_COMM_WORLD);
  throw std::runtime_error("rank " + std::to_string(first) + ": " + text);
}

GlobalExtent globalExtent(const TetMesh& local) {
  const double inf = std::numeric_limits<double>::infinity();
  const bool has = local.vertexCount() > 0;
  double lo[4] = {local.bounds().lo.x, local.bounds().lo.y, local.bounds().lo.z,
                  has ? local.scalarMin() : inf};
  double hi[4] = {local.bounds().hi.x, local.bounds().hi.y, local.bounds().hi.z,
                  has ? local.scalarMax() : -inf};
  uint64_t counts[2] = {local.tetCount(), local.vertexCount()};
  MPI_Allreduce(MPI_IN_PLACE, lo, 4, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, hi, 4, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, counts, 2, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  GlobalExtent e;
  e.bounds.lo = {lo[0], lo[1], lo[2]};
  e.bounds.hi = {hi[0], hi[1], hi[2]};
  e.scalarMin = lo[3] <= hi[3] ? lo[3] : 0.0;
  e.scalarMax = lo[3] <= hi[3] ? hi[3] : 0.0;
  e.tets = counts[0];
  e.vertices = counts[1];
  return e;
}

std::vector<glm::dvec3> allGather(const std::vector<glm::dvec3>& local) {
  const int size = worldSize();
  const Contiguous point(3, MPI_DOUBLE);
  int mine = checkedCount(local.size(), "allGather");
  std::vector<int> counts(static_cast<size_t>(size)), displs(static_cast<size_t>(size));
  MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  uint64_t total = 0;
  for (int r = 0; r < size; ++r) {
    displs[r] = checkedCount(total, "allGather");
    total += uint64_t(counts[r]);
  }
  std::vector<glm::dvec3> all(total);
  MPI_Allgatherv(local.data(), mine, point.type, all.data(), counts.data(), displs.data(),
                 point.type, MPI_COMM_WORLD);
  return all;
}

TetMesh exchange(std::vector<TetMesh>& outgoing, uint64_t& bytesSent) {
  const int size = worldSize(), rank = worldRank();
  if (int(outgoing.size()) != size)
    throw std::invalid_argument("exchange: " + std::to_string(outgoing.size()) + " meshes for " +
                                std::to_string(size) + " ranks");
  // Send buffers: the other ranks' meshes back to back in rank order (vertex indices stay
  // local to each mesh); this rank's own mesh stays here, uncopied.
  std::vector<int> sendVerts(static_cast<size_t>(size)), sendTets(static_cast<size_t>(size));
  std::vector<int> vertDispls(static_cast<size_t>(size)), tetDispls(static_cast<size_t>(size));
  uint64_t verts = 0, tets = 0;
  for (int r = 0; r < size; ++r) {
    vertDispls[r] = checkedCount(verts, "exchange");
    tetDispls[r] = checkedCount(tets, "exchange");
    sendVerts[r] = r == rank ? 0 : checkedCount(outgoing[r].vertexCount(), "exchange");
    sendTets[r] = r == rank ? 0 : checkedCount(outgoing[r].tetCount(), "exchange");
    verts += uint64_t(sendVerts[r]);
    tets += uint64_t(sendTets[r]);
  }
  bytesSent = verts * (sizeof(glm::dvec3) + sizeof(double)) + tets * sizeof(Tet);
  std::vector<glm::dvec3> positions;
  std::vector<double> scalars;
  std::vector<Tet> cells;
  positions.reserve(verts);
  scalars.reserve(verts);
  cells.reserve(tets);
  for (int r = 0; r < size; ++r) {
    if (r == rank) continue;
    const TetMesh& m = outgoing[r];
    positions.insert(positions.end(), m.positions().begin(), m.positions().end());
    scalars.insert(scalars.end(), m.scalars().begin(), m.scalars().end());
    cells.insert(cells.end(), m.tets().begin(), m.tets().end());
    outgoing[r] = TetMesh();
  }
  std::vector<int> recvVerts(static_cast<size_t>(size)), recvTets(static_cast<size_t>(size));
  MPI_Alltoall(sendVerts.data(), 1, MPI_INT, recvVerts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  MPI_Alltoall(sendTets.data(), 1, MPI_INT, recvTets.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::vector<int> recvVertDispls(static_cast<size_t>(size)),
      recvTetDispls(static_cast<size_t>(size));
  uint64_t inVerts = 0, inTets = 0;
  for (int r = 0; r < size; ++r) {
    recvVertDispls[r] = checkedCount(inVerts, "exchange");
    recvTetDispls[r] = checkedCount(inTets, "exchange");
    inVerts += uint64_t(recvVerts[r]);
    inTets += uint64_t(recvTets[r]);
  }
  std::vector<glm::dvec3> inPositions(inVerts);
  std::vector<double> inScalars(inVerts);
  std::vector<Tet> inCells(inTets);
  const Contiguous point(3, MPI_DOUBLE), tet(4, MPI_UINT32_T);
  MPI_Alltoallv(positions.data(), sendVerts.data(), vertDispls.data(), point.type,
                inPositions.data(), recvVerts.data(), recvVertDispls.data(), point.type,
                MPI_COMM_WORLD);
  MPI_Alltoallv(scalars.data(), sendVerts.data(), vertDispls.data(), MPI_DOUBLE, inScalars.data(),
                recvVerts.data(), recvVertDispls.data(), MPI_DOUBLE, MPI_COMM_WORLD);
  MPI_Alltoallv(cells.data(), sendTets.data(), tetDispls.data(), tet.type, inCells.data(),
                recvTets.data(), recvTetDispls.data(), tet.type, MPI_COMM_WORLD);
  positions = {};
  scalars = {};
  cells = {};
  std::vector<TetMesh> parts;
  parts.push_back(std::move(outgoing[size_t(rank)]));
  outgoing[size_t(rank)] = TetMesh();
  if (inTets == 0) return std::move(parts[0]);
  // Each sender's vertex numbers are local to its part: shift them into the concatenation.
  for (int r = 0; r < size; ++r) {
    for (int i = 0; i < recvTets[r]; ++i) {
      Tet& t = inCells[size_t(recvTetDispls[r] + i)];
      for (uint32_t& v : t) {
        if (v >= uint32_t(recvVerts[r]))
          throw std::runtime_error("exchange: rank " + std::to_string(r) +
                                   " sent a tet with vertex " + std::to_string(v) + " of " +
                                   std::to_string(recvVerts[r]));
        v += uint32_t(recvVertDispls[r]);
      }
    }
  }
  const std::string name = parts[0].scalarName();
  parts.emplace_back(std::move(inPositions), std::move(inCells), std::move(inScalars), name);
  // The vertices on the planes arrive once from every side: weld them into one.
  return mergeMeshes(parts);
}

Image composite(const Image& local, const std::vector<int>& order, CompositeMethod method,
                uint64_t& bytesSent) {
  const int size = worldSize(), rank = worldRank();
  if (int(order.size()) != size)
    throw std::invalid_argument("composite: an order of " + std::to_string(order.size()) +
                                " ranks for " + std::to_string(size));
  std::vector<int> position(size_t(size), -1);
  for (int i = 0; i < size; ++i) position[size_t(order[i])] = i;
  const int pixels = checkedCount(uint64_t(local.width) * local.height, "composite");
  const uint64_t imageBytes = uint64_t(pixels) * 4 * sizeof(float);
  const Contiguous pixel(4, MPI_FLOAT);
  Image result;
  if (rank == 0) result = Image(local.width, local.height);
  if (method == CompositeMethod::kReduce) {
    // A communicator whose ranks are the visibility order: MPI reduces non-commutative
    // operations in rank order, front to back.
    MPI_Comm visibility;
    MPI_Comm_split(MPI_COMM_WORLD, 0, position[size_t(rank)], &visibility);
    MPI_Op over;
    MPI_Op_create(&overOperation, 0, &over);
    const int root = position[0];
    MPI_Reduce(local.rgba.data(), rank == 0 ? result.rgba.data() : nullptr, pixels, pixel.type,
               over, root, visibility);
    MPI_Op_free(&over);
    MPI_Comm_free(&visibility);
    // A tree reduction sends each rank's partial image once, except the root's.
    bytesSent = position[size_t(rank)] == root ? 0 : imageBytes;
    return result;
  }
  std::vector<float> all;
  if (rank == 0) all.resize(size_t(size) * size_t(pixels) * 4);
  MPI_Gather(local.rgba.data(), pixels, pixel.type, all.data(), pixels, pixel.type, 0,
             MPI_COMM_WORLD);
  bytesSent = rank == 0 ? 0 : imageBytes;
  if (rank != 0) return result;
  // Back to front: result ← layer over result, starting from the backmost.
  std::fill(result.rgba.begin(), result.rgba.end(), 0.0f);
  for (int i = size - 1; i >= 0; --i)
    compositeOverPixels(all.data() + size_t(order[i]) * size_t(pixels) * 4, result.rgba.data(),
                        size_t(pixels));
  return result;
}

void barrier() { MPI_Barrier(MPI_COMM_WORLD); }

std::vector<std::string> gatherText(const std::string& local) {
  const int size = worldSize(), rank = worldRank();
  int length = checkedCount(local.size(), "gatherText");
  std::vector<int> lengths(static_cast<size_t>(size)), displs(static_cast<size_t>(size));
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::string all;
  if (rank == 0) {
    uint64_t total = 0;
    for (int r = 0; r < size; ++r) {
      displs[r] = checkedCount(total, "gatherText");
      total += uint64_t(lengths[r]);
    }
    all.resize(total);
  }
  MPI_Gatherv(local.data(), length, MPI_CHAR, all.data(), lengths.data(), displs.data(), MPI_CHAR,
              0, MPI_COMM_WORLD);
  std::vector<std::string> out;
  if (rank == 0)
    for (int r = 0; r < size; ++r) out.push_back(all.substr(size_t(displs[r]), size_t(lengths[r])));
  return out;
}

}  // namespace tet::mpi
