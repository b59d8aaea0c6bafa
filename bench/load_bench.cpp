// SPDX-License-Identifier: AGPL-3.0-or-later
// Loading speed and memory of one mesh file: `load_bench FILE [--field NAME] [--runs K]`
// reads FILE K times with readMesh() (default 3) and prints the file size, the median load
// time, MB/s (10^6 bytes of the file, and of the .ele beside a .node, per second), the
// median CPU seconds of all threads (what a shared machine's load does not inflate), the peak
// resident memory of this process, the mesh's own size, and the difference: what loading
// held beyond the mesh it built. Run it in a fresh process per file (the peak is the
// process's). The file is read from the page cache after the first run: run it once first,
// or read the first run's time, to see a cold file.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/mesh_reader.h"

namespace {

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;
}

// CPU seconds of every thread of the process.
double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double currentRssMb() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return double(resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

/// The bytes a TetMesh holds in its arrays.
double meshMb(const tet::TetMesh& mesh) {
  const double bytes = double(mesh.vertexCount()) * (sizeof(glm::dvec3) + sizeof(double)) +
                       double(mesh.tetCount()) * sizeof(tet::Tet) +
                       double(mesh.reorientedTets().size()) * sizeof(uint32_t);
  return bytes / (1024.0 * 1024.0);
}

}  // namespace

int main(int argc, char** argv) {
  std::string path, field;
  int runs = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--field" && i + 1 < argc) {
      field = argv[++i];
    } else if (a == "--runs" && i + 1 < argc) {
      runs = std::max(1, std::stoi(argv[++i]));
    } else if (path.empty() && a[0] != '-') {
      path = a;
    } else {
      std::fprintf(stderr, "usage: load_bench FILE [--field NAME] [--runs K]\n");
      return 2;
    }
  }
  if (path.empty()) {
    std::fprintf(stderr, "usage: load_bench FILE [--field NAME] [--runs K]\n");
    return 2;
  }
  try {
    namespace fs = std::filesystem;
    double bytes = double(fs::file_size(path));
    if (fs::path(path).extension() == ".node") {
      fs::path ele = path;
      ele.replace_extension(".ele");
      bytes += double(fs::file_size(ele));
    }
    const double baseline = currentRssMb();
    tet::MeshReadOptions options;
    options.field = field;
    std::vector<double> seconds, cpu;
    size_t tets = 0, vertices = 0;
    double mesh = 0.0;
    for (int r = 0; r < runs; ++r) {
      const auto start = std::chrono::steady_clock::now();
      const double cpuStart = cpuSeconds();
      const tet::TetMesh m = tet::readMesh(path, options);
      seconds.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      cpu.push_back(cpuSeconds() - cpuStart);
      tets = m.tetCount();
      vertices = m.vertexCount();
      mesh = meshMb(m);
    }
    std::vector<double> sorted = seconds;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    std::sort(cpu.begin(), cpu.end());
    const double cpuMedian = cpu[cpu.size() / 2];
    const double peak = peakRssMb();
    std::printf("%s: %.1f MB, %zu vertices, %zu tets\n", path.c_str(), bytes / 1e6, vertices, tets);
    std::printf("load: median %.3f s of %d (first %.3f s), %.0f MB/s; CPU of all threads %.3f s\n",
                median, runs, seconds[0], bytes / 1e6 / median, cpuMedian);
    std::printf(
        "memory: peak RSS %.1f MiB, before loading %.1f MiB, mesh %.1f MiB, "
        "peak - before - mesh %.1f MiB\n",
        peak, baseline, mesh, peak - baseline - mesh);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "load_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
