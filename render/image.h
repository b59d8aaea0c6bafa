// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

namespace tet {

/// Bytes one pixel of an Image holds: C.r, C.g, C.b and A as floats.
inline constexpr uint64_t kImageBytesPerPixel = 4 * sizeof(float);

/// Memory the system can still give this process, in bytes: MemAvailable of /proc/meminfo
/// (or else the free physical pages, sysconf), and under an address-space limit (RLIMIT_AS:
/// ulimit -v, prlimit --as) no more than the limit less what the process has mapped;
/// nullopt when nothing is known.
std::optional<uint64_t> availableMemoryBytes();

/// A "Vm…" figure of this process from /proc/self/status in bytes (`key`: "VmSize",
/// "VmRSS", "VmHWM", …); nullopt when it cannot be read.
std::optional<uint64_t> processStatusBytes(const std::string& key);

/// Throws std::runtime_error, one line naming `what`, the bytes needed and the bytes
/// available, when `bytes` exceed the memory available. Call it before the work starts.
void requireMemory(uint64_t bytes, const std::string& what);

/// A rendered image: per pixel the premultiplied colour C and the opacity A = 1 − T(∞)
/// (docs/conventions.md §5), linear, row 0 at the top. Compose over a background with composited().
struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> rgba;  ///< width·height·4 floats: C.r, C.g, C.b, A

  Image() = default;
  /// A black, transparent image. Throws std::invalid_argument for a negative size and
  /// std::runtime_error (naming the size and the bytes) when it cannot fit in memory.
  Image(int w, int h);
  float* pixel(int x, int y) { return &rgba[(size_t(y) * width + x) * 4]; }
  const float* pixel(int x, int y) const { return &rgba[(size_t(y) * width + x) * 4]; }

  /// C + T·background per pixel, RGB only (docs/conventions.md §5 "pixel value written").
  std::vector<float> composited(const glm::dvec3& background) const {
    std::vector<float> rgb(size_t(width) * height * 3);
    for (size_t i = 0; i < size_t(width) * height; ++i) {
      const double t = 1.0 - rgba[i * 4 + 3];
      for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = float(rgba[i * 4 + c] + t * background[c]);
    }
    return rgb;
  }
};

}  // namespace tet
