// SPDX-License-Identifier: AGPL-3.0-or-later
// The PNG encoder (io/png_file.h), after the PNG specification (W3C, 2nd edition): chunks,
// the five row filters and the zlib stream of the filtered rows.
#include "io/png_file.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tet {
namespace {

void putU32(std::vector<uint8_t>& out, uint32_t v) {
  out.push_back(uint8_t(v >> 24));
  out.push_back(uint8_t(v >> 16));
  out.push_back(uint8_t(v >> 8));
  out.push_back(uint8_t(v));
}

// A chunk: length, type, data, and the CRC-32 of type and data.
void putChunk(std::vector<uint8_t>& out, const char (&type)[5], const uint8_t* data,
              size_t size) {
  putU32(out, uint32_t(size));
  const size_t typeAt = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data, data + size);
  putU32(out, uint32_t(crc32(0L, out.data() + typeAt, uInt(size + 4))));
}

// OpenImageIO's float → 8-bit conversion (its convert_type<float, uint8_t>: roundf of v·255
// in float, then a clamp), on a value already in [0, 1] or NaN.
uint8_t quantise(float v) {
  if (!(v >= 0.0f)) return 0;  // NaN (and anything below 0)
  const float scaled = std::roundf(v * 255.0f);
  return scaled >= 255.0f ? 255 : uint8_t(scaled);
}

uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return uint8_t(a);
  return uint8_t(pb <= pc ? b : c);
}

// Row `row` (bytes per pixel 3) filtered by `type` against `above` (zeros for the first row).
void filterRow(int type, const uint8_t* row, const uint8_t* above, size_t n, uint8_t* out) {
  constexpr size_t bpp = 3;
  for (size_t i = 0; i < n; ++i) {
    const int a = i >= bpp ? row[i - bpp] : 0;
    const int b = above[i];
    const int c = i >= bpp ? above[i - bpp] : 0;
    int predicted = 0;
    switch (type) {
      case 1: predicted = a; break;
      case 2: predicted = b; break;
      case 3: predicted = (a + b) / 2; break;
      case 4: predicted = paeth(a, b, c); break;
      default: break;
    }
    out[i] = uint8_t(row[i] - predicted);
  }
}

void checkText(const std::string& keyword, const std::string& value) {
  bool printable = !keyword.empty() && keyword.size() <= 79 && keyword.front() != ' ' &&
                   keyword.back() != ' ';
  for (const unsigned char ch : keyword)
    printable &= (ch >= 32 && ch <= 126) || ch >= 161;
  if (!printable)
    throw std::invalid_argument("PNG text keyword '" + keyword +
                                "' must be 1-79 printable Latin-1 characters");
  if (value.find('\0') != std::string::npos)
    throw std::invalid_argument("PNG text '" + keyword + "' holds a NUL character");
}

}  // namespace

std::vector<uint8_t> encodePngRgb8(int width, int height, const float* rgb,
                                   const std::vector<std::pair<std::string, std::string>>& texts) {
  // PNG allows 2³¹ − 1 per side; the bound here keeps a row's bytes and the zlib input in range.
  if (width <= 0 || height <= 0 || width > (1 << 24) || height > (1 << 24) ||
      uint64_t(width) * 3 * uint64_t(height) > (uint64_t(1) << 32) - (uint64_t(1) << 26)) {
    std::ostringstream msg;
    msg << "PNG size " << width << "x" << height << " is out of range";
    throw std::invalid_argument(msg.str());
  }
  for (const auto& [keyword, value] : texts) checkText(keyword, value);

  const size_t rowBytes = size_t(width) * 3;
  // The filtered image: each row its filter byte, then the row.
  std::vector<uint8_t> filtered((rowBytes + 1) * size_t(height));
  std::vector<uint8_t> above(rowBytes, 0), row(rowBytes);
  std::array<std::vector<uint8_t>, 5> trial;
  for (auto& t : trial) t.resize(rowBytes);
  for (int y = 0; y < height; ++y) {
    const float* in = rgb + size_t(y) * rowBytes;
    for (size_t i = 0; i < rowBytes; ++i) row[i] = quantise(in[i]);
    int best = 0;
    uint64_t bestSum = std::numeric_limits<uint64_t>::max();
    for (int type = 0; type < 5; ++type) {
      filterRow(type, row.data(), above.data(), rowBytes, trial[size_t(type)].data());
      uint64_t sum = 0;  // the bytes as signed: small differences either way cost little
      for (const uint8_t v : trial[size_t(type)]) sum += v < 128 ? v : 256 - v;
      if (sum < bestSum) bestSum = sum, best = type;
    }
    uint8_t* out = filtered.data() + size_t(y) * (rowBytes + 1);
    out[0] = uint8_t(best);
    std::copy(trial[size_t(best)].begin(), trial[size_t(best)].end(), out + 1);
    above.swap(row);
  }

  uLongf packedSize = compressBound(uLong(filtered.size()));
  std::vector<uint8_t> packed(packedSize);
  if (compress2(packed.data(), &packedSize, filtered.data(), uLong(filtered.size()), 6) != Z_OK)
    throw std::runtime_error("PNG: zlib could not compress the image");
  packed.resize(packedSize);

  static constexpr uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> out(kSignature, kSignature + 8);
  out.reserve(packed.size() + 1024);
  std::vector<uint8_t> header;
  putU32(header, uint32_t(width));
  putU32(header, uint32_t(height));
  // Bit depth 8, colour type 2 (RGB), deflate, adaptive filtering, no interlace.
  header.insert(header.end(), {8, 2, 0, 0, 0});
  putChunk(out, "IHDR", header.data(), header.size());
  for (const auto& [keyword, value] : texts) {
    std::vector<uint8_t> text(keyword.begin(), keyword.end());
    text.push_back(0);
    text.insert(text.end(), value.begin(), value.end());
    putChunk(out, "tEXt", text.data(), text.size());
  }
  // IDAT chunks of at most 1 MiB (any split is valid; decoders join them).
  constexpr size_t kIdat = size_t(1) << 20;
  for (size_t at = 0; at < packed.size(); at += kIdat)
    putChunk(out, "IDAT", packed.data() + at, std::min(kIdat, packed.size() - at));
  putChunk(out, "IEND", nullptr, 0);
  return out;
}

}  // namespace tet
