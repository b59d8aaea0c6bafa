// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/run_stats.h"

#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "io/atomic_file.h"

namespace tet {

namespace {

// A "Vm...:" line of /proc/self/status in KiB, or -1.
double statusKib(const char* format) {
  double kib = -1.0;
  if (std::FILE* status = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, status))
      if (std::sscanf(line, format, &kib) == 1) break;
    std::fclose(status);
  }
  return kib;
}

}  // namespace

double peakRssMb() {
  // VmHWM: this program's own peak. getrusage's ru_maxrss survives execve, so a process
  // started by a large parent (a Python benchmark driver, say) would report the parent's.
  const double kib = statusKib("VmHWM: %lf kB");
  if (kib >= 0.0) return kib / 1024.0;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

uint64_t residentBytes() {
  const double kib = statusKib("VmRSS: %lf kB");
  return kib > 0.0 ? uint64_t(kib * 1024.0) : 0;
}

void writeTextFile(const std::string& path, const std::string& text) {
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = temporaryBeside(target);
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(path + ": cannot write");
    out << text;
    if (!out) throw std::runtime_error(path + ": write failed");
  }
  commitTemporary(tmp, target);
}

void writeJsonFile(const std::string& path, const nlohmann::json& json) {
  writeTextFile(path, json.dump(2) + "\n");
}

}  // namespace tet
