// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/raw_volume.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace tet {

size_t rawTypeSize(RawType type) {
  switch (type) {
    case RawType::kUint8:
      return 1;
    case RawType::kUint16:
      return 2;
    case RawType::kFloat32:
      return 4;
  }
  return 1;
}

std::optional<GridDims> parseDims(std::string_view text) {
  uint32_t v[3] = {0, 0, 0};
  const char* p = text.data();
  const char* end = text.data() + text.size();
  for (int i = 0; i < 3; ++i) {
    auto [next, ec] = std::from_chars(p, end, v[i]);
    if (ec != std::errc() || v[i] < 1 || v[i] > (1u << 20)) return std::nullopt;
    p = next;
    if (i < 2) {
      if (p == end || (*p != 'x' && *p != 'X')) return std::nullopt;
      ++p;
    }
  }
  if (p != end) return std::nullopt;
  return GridDims{v[0], v[1], v[2]};
}

std::optional<std::pair<GridDims, RawType>> parseRawFileName(std::string_view path) {
  const std::string name = std::filesystem::path(path).filename().string();
  const std::string_view n(name);
  if (n.size() < 4 || n.substr(n.size() - 4) != ".raw") return std::nullopt;
  const std::string_view stem = n.substr(0, n.size() - 4);
  const size_t typeSep = stem.rfind('_');
  if (typeSep == std::string_view::npos) return std::nullopt;
  const auto type = parseRawType(stem.substr(typeSep + 1));
  if (!type) return std::nullopt;
  const size_t dimSep = stem.rfind('_', typeSep - 1);
  if (dimSep == std::string_view::npos || typeSep == 0) return std::nullopt;
  const auto dims = parseDims(stem.substr(dimSep + 1, typeSep - dimSep - 1));
  if (!dims) return std::nullopt;
  return std::make_pair(*dims, *type);
}

TetMesh rawVolumeFromBytes(const unsigned char* data, size_t size, const GridDims& dims,
                           RawType type, const RawVolumeOptions& options,
                           const std::string& source) {
  const uint64_t count = dims.pointCount();
  const uint64_t expected = count * rawTypeSize(type);
  if (size != expected) {
    std::ostringstream msg;
    msg << source << ": file has " << size << " bytes, but " << dims.nx << "x" << dims.ny << "x"
        << dims.nz << " " << rawTypeName(type) << " needs " << expected;
    throw std::runtime_error(msg.str());
  }
  if (dims.cellCount() == 0) {
    std::ostringstream msg;
    msg << source << ": grid " << dims.nx << "x" << dims.ny << "x" << dims.nz
        << " has no cells (every dimension must be at least 2)";
    throw std::runtime_error(msg.str());
  }
  std::vector<double> scalars(count);
  for (uint64_t i = 0; i < count; ++i) {
    switch (type) {
      case RawType::kUint8:
        scalars[i] = data[i];
        break;
      case RawType::kUint16:
        scalars[i] = double(data[2 * i] | (data[2 * i + 1] << 8));
        break;
      case RawType::kFloat32: {
        const uint32_t bits = uint32_t(data[4 * i]) | uint32_t(data[4 * i + 1]) << 8 |
                              uint32_t(data[4 * i + 2]) << 16 | uint32_t(data[4 * i + 3]) << 24;
        float f;
        std::memcpy(&f, &bits, 4);
        scalars[i] = f;
        break;
      }
    }
  }
  try {
    return gridToTetMesh(dims, regularGridPoints(dims, options.origin, options.spacing),
                         std::move(scalars), options.split, "scalar");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
}

TetMesh readRawVolume(const std::string& path, const RawVolumeOptions& options) {
  std::optional<GridDims> dims = options.dims;
  std::optional<RawType> type = options.type;
  if (!dims || !type) {
    const auto fromName = parseRawFileName(path);
    if (fromName) {
      if (!dims) dims = fromName->first;
      if (!type) type = fromName->second;
    }
  }
  if (!dims || !type) {
    throw std::runtime_error(path +
                             ": a raw volume needs its grid dimensions NXxNYxNZ and value type (" +
                             enumChoices<RawType>(kRawTypeNames, " | ", " | ") +
                             "), as options or in a name ending in _NXxNYxNZ_TYPE.raw");
  }
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot open: " + ec.message());
  // Check the size before allocating anything: a name can lie.
  const uint64_t expected = dims->pointCount() * rawTypeSize(*type);
  if (size != expected) {
    std::ostringstream msg;
    msg << path << ": file has " << size << " bytes, but " << dims->nx << "x" << dims->ny << "x"
        << dims->nz << " " << rawTypeName(*type) << " needs " << expected;
    throw std::runtime_error(msg.str());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  std::vector<unsigned char> bytes(size);
  in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size));
  if (!in) throw std::runtime_error(path + ": read failed");
  return rawVolumeFromBytes(bytes.data(), bytes.size(), *dims, *type, options, path);
}

}  // namespace tet
