// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/run_stats.h"

#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "io/atomic_file.h"
#include "render/image.h"

namespace tet {

double peakRssMb() {
  // VmHWM: this program's own peak. getrusage's ru_maxrss survives execve, so a process
  // started by a large parent (a Python benchmark driver, say) would report the parent's.
  if (const auto peak = processStatusBytes("VmHWM")) return double(*peak) / (1024.0 * 1024.0);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

uint64_t anonymousResidentBytes() { return processStatusBytes("RssAnon").value_or(0); }
uint64_t fileResidentBytes() { return processStatusBytes("RssFile").value_or(0); }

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
