// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/image.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace tet {
namespace {

std::string humanBytes(uint64_t bytes) {
  char text[32];
  const double b = double(bytes);
  if (b >= 1e9)
    std::snprintf(text, sizeof text, "%.1f GB", b / 1e9);
  else
    std::snprintf(text, sizeof text, "%.1f MB", b / 1e6);
  return text;
}

std::optional<uint64_t> systemMemoryAvailable() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  uint64_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024;
  const long pages = ::sysconf(_SC_AVPHYS_PAGES), pageSize = ::sysconf(_SC_PAGESIZE);
  if (pages > 0 && pageSize > 0) return uint64_t(pages) * uint64_t(pageSize);
  return std::nullopt;
}

// Under an address-space limit (ulimit -v, prlimit --as) an allocation fails once the
// process's mappings reach it, whatever the system has free: the limit less VmSize.
std::optional<uint64_t> addressSpaceLeft() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return std::nullopt;
  const auto mapped = processStatusBytes("VmSize");
  if (!mapped) return std::nullopt;
  return limit.rlim_cur > *mapped ? uint64_t(limit.rlim_cur) - *mapped : 0;
}

}  // namespace

std::optional<uint64_t> processStatusBytes(const std::string& key) {
  std::ifstream status("/proc/self/status");
  const std::string prefix = key + ":";
  for (std::string line; std::getline(status, line);)
    if (line.rfind(prefix, 0) == 0) return std::stoull(line.substr(prefix.size())) * 1024;
  return std::nullopt;
}

std::optional<uint64_t> availableMemoryBytes() {
  const auto system = systemMemoryAvailable(), space = addressSpaceLeft();
  if (system && space) return std::min(*system, *space);
  return system ? system : space;
}

void requireMemory(uint64_t bytes, const std::string& what) {
  const auto available = availableMemoryBytes();
  if (!available || bytes <= *available) return;
  std::ostringstream msg;
  msg << what << " needs " << bytes << " bytes (" << humanBytes(bytes) << ") but only "
      << humanBytes(*available) << " of memory is available";
  throw std::runtime_error(msg.str());
}

Image::Image(int w, int h) : width(w), height(h) {
  if (w < 0 || h < 0)
    throw std::invalid_argument("image size " + std::to_string(w) + "x" + std::to_string(h) +
                                " is negative");
  const uint64_t pixels = uint64_t(w) * uint64_t(h);  // below 2^62
  const uint64_t bytes =
      pixels > UINT64_MAX / kImageBytesPerPixel ? UINT64_MAX : pixels * kImageBytesPerPixel;
  // Small images never ask: reading /proc/meminfo costs more than they do.
  if (bytes > (uint64_t(64) << 20))
    requireMemory(bytes, "image " + std::to_string(w) + "x" + std::to_string(h) + " (" +
                             std::to_string(kImageBytesPerPixel) + " bytes per pixel)");
  rgba.assign(size_t(pixels) * 4, 0.0f);
}

}  // namespace tet
