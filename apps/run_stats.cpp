// SPDX-License-Identifier: AGPL-3.0-or-later
#include "apps/run_stats.h"

#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace tet {

double peakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

void writeJsonFile(const std::string& path, const nlohmann::json& json) {
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = target.parent_path() / (".tmp-" + std::to_string(::getpid()) +
                                                            "-" + target.filename().string());
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error(path + ": cannot write");
    out << json.dump(2) << "\n";
    if (!out) throw std::runtime_error(path + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot replace: " + ec.message());
  }
}

}  // namespace tet
