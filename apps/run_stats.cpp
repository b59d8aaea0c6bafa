// SPDX-License-Identifier: AGPL-3.0-or-later
#include "apps/run_stats.h"

#include <sys/resource.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "io/atomic_file.h"

namespace tet {

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

void writeJsonFile(const std::string& path, const nlohmann::json& json) {
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = temporaryBeside(target);
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(path + ": cannot write");
    out << json.dump(2) << "\n";
    if (!out) throw std::runtime_error(path + ": write failed");
  }
  commitTemporary(tmp, target);
}

}  // namespace tet
