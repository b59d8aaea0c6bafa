// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/atomic_file.h"

#include <unistd.h>

#include <stdexcept>
#include <string>

namespace tet {

std::filesystem::path temporaryBeside(const std::filesystem::path& target) {
  return target.parent_path() /
         (".tmp-" + std::to_string(::getpid()) + "-" + target.filename().string());
}

void commitTemporary(const std::filesystem::path& tmp, const std::filesystem::path& target) {
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(target.string() + ": cannot replace: " + ec.message());
  }
}

}  // namespace tet
