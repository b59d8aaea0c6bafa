// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "mesh/grid.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// Sample type of a headerless .raw volume (little-endian, x fastest).
enum class RawType { kUint8, kUint16, kFloat32 };
/// The one name table of RawType.
inline constexpr EnumName<RawType> kRawTypeNames[] = {
    {RawType::kUint8, "uint8"}, {RawType::kUint16, "uint16"}, {RawType::kFloat32, "float32"}};
inline std::optional<RawType> parseRawType(std::string_view name) {
  return parseEnum<RawType>(kRawTypeNames, name);
}
inline const char* rawTypeName(RawType type) { return enumName<RawType>(kRawTypeNames, type); }
size_t rawTypeSize(RawType type);

/// How to read a .raw volume; dims and type default to those in the file name.
struct RawVolumeOptions {
  std::optional<GridDims> dims;
  std::optional<RawType> type;
  GridSplit split = GridSplit::kAlt5;
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
};

/// Dimensions and type from a name ending in `_NXxNYxNZ_TYPE.raw` (docs/conventions.md §8).
std::optional<std::pair<GridDims, RawType>> parseRawFileName(std::string_view path);

/// "64x64x64" → dims; nullopt when malformed or any count is below 1 or above 2^20.
std::optional<GridDims> parseDims(std::string_view text);

/// Reads a .raw volume and tetrahedralises its grid. Throws std::runtime_error naming the
/// file and the value at fault (missing dims, size that disagrees with them, ...).
TetMesh readRawVolume(const std::string& path, const RawVolumeOptions& options);

/// The same from bytes in memory; `source` names them in error messages.
TetMesh rawVolumeFromBytes(const unsigned char* data, size_t size, const GridDims& dims,
                           RawType type, const RawVolumeOptions& options,
                           const std::string& source);

}  // namespace tet
