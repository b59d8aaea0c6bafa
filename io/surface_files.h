// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "mesh/surface.h"

namespace tet {

/// Surface file formats, chosen by extension.
enum class SurfaceFormat {
  kOff,    ///< Geomview OFF (also COFF/NOFF headers), polygons fanned into triangles
  kStl,    ///< STL, ASCII or binary (little-endian float32), equal vertices merged
  kPly,    ///< PLY, ascii / binary_little_endian / binary_big_endian, vertex + face elements
  kPoly,   ///< TetGen .poly PLC: facets of polygons with holes, volume holes, regions
  kSmesh,  ///< TetGen .smesh PLC: one polygon per facet, volume holes, regions
};

/// The format of `path` by its extension (.off .stl .ply .poly .smesh), case-insensitive.
std::optional<SurfaceFormat> surfaceFormatOf(const std::string& path);

/// Parses a surface held in memory; `source` names it in errors ("file:line: ..." for text,
/// "file: byte N: ..." for binary). A .poly/.smesh whose node list is empty (points in a
/// separate .node) needs `separateNode`, that file's text. Throws std::runtime_error on
/// bad input: truncated data, counts that disagree with the data, indices out of range,
/// NaN/Inf coordinates, headers claiming more than the bytes left.
Surface parseSurface(std::string_view bytes, SurfaceFormat format, const std::string& source,
                     std::string_view separateNode = {});

/// Reads a surface file (and, for a .poly/.smesh with an empty node list, the .node beside
/// it). The result is validated (Surface::validate).
Surface readSurface(const std::string& path);

}  // namespace tet
