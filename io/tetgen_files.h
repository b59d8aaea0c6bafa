// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "io/point_fields.h"
#include "io/text_reader.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// The contents of a TetGen `.node` / `.ele` / `.face` triple, 0-based in memory.
struct TetGenFiles {
  std::vector<glm::dvec3> points;
  /// Node attribute columns as "attribute0", "attribute1", …, then the boundary markers
  /// (when the file has them) as "boundary_marker".
  std::vector<PointField> fields;
  std::vector<Tet> tets;
  std::vector<std::array<uint32_t, 3>> faces;  ///< from `.face`, when present
  int firstIndex = 0;                          ///< 0 or 1, from the first node's number
};

/// Reads a `.node` section (header line then one line per point) from `reader`: points,
/// attribute columns and markers into `out`, index base from the first point's number as
/// TetGen does (0 → 0-based, else 1-based; the numbers must then run consecutively).
/// A header count of 0 leaves `out.points` empty (a .poly/.smesh with a separate .node).
/// Throws std::runtime_error "source:line: ..." on bad input; checks the count against the
/// bytes left before allocating.
void readNodeSection(TextReader& reader, TetGenFiles& out);

/// Parses TetGen files held in memory. `face` may be empty (no .face). The names are used
/// in error messages only; `tuning` (for tests) changes how records are cut and parsed,
/// never what is read.
TetGenFiles parseTetGen(std::string_view node, std::string_view ele, std::string_view face,
                        const std::string& nodeName, const std::string& eleName,
                        const std::string& faceName,
                        const TextReader::RecordTuning& tuning = {});

/// Reads `X.node`, `X.ele` beside it (required) and `X.face` (when present).
TetGenFiles readTetGenFiles(const std::string& nodePath,
                            const TextReader::RecordTuning& tuning = {});

/// Reads a TetGen mesh with the scalar picked by `field` (selectField(); "" = attribute0,
/// a constant 0 when the file has no attributes).
TetMesh readTetGenMesh(const std::string& nodePath, const std::string& field);

/// Builds a TetMesh from parsed files (the scalar picked by `field`; `source` for errors).
TetMesh tetGenToMesh(TetGenFiles files, const std::string& field, const std::string& source);

/// Writes `X.node` (0-based, the scalar as attribute 0 named in a comment, then any
/// `extraFields` of one component as further attributes) and `X.ele` beside it, through
/// temporary files renamed at the end, so a failure leaves nothing behind.
void writeTetGen(const std::string& nodePath, const TetMesh& mesh,
                 const std::vector<PointField>& extraFields = {});

}  // namespace tet
