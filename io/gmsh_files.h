// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "io/point_fields.h"
#include "mesh/tet_mesh.h"

namespace tet {

/// What a Gmsh `.msh` (2.2 or 4.1, ASCII or binary) or Medit `.mesh` file holds once
/// decoded: every node, the 3-D cells split into tetrahedra (mesh/cell_split.h; 2-D and
/// lower elements are read and dropped), the region of every tet and the node data.
struct GmshMesh {
  std::vector<glm::dvec3> points;  ///< every node of the file, in file order
  std::vector<uint64_t> nodeTags;  ///< each point's tag in the file (Medit: 1, 2, …)
  std::vector<Tet> tets;           ///< 0-based indices into `points`
  /// Per tet, the region of the cell it came from: Gmsh's physical tag (the first one of
  /// the element, 0 when it has none) or Medit's reference number.
  std::vector<int> tetRegion;
  /// Gmsh `$PhysicalNames` of dimension 3, by tag (Medit: none).
  std::map<int, std::string> regionNames;
  /// `$NodeData` sections by their name (the first string tag); a repeated name (a later
  /// time step) gets "_step<N>" appended. Nodes a section does not list hold 0.
  std::vector<PointField> fields;
  /// `$ElementData` sections of the 3-D cells, named as `fields`: one tuple per cell, in
  /// cell order (cells a section does not list hold 0; other elements' values are dropped).
  std::vector<PointField> cellFields;
  std::vector<uint32_t> tetCell;   ///< per tet, the 3-D cell it came from (0-based, file order)
  std::vector<uint64_t> cellTags;  ///< Gmsh: each 3-D cell's element tag (Medit: empty)
  size_t cellCount = 0;  ///< 3-D cells read (before the split)
};

/// One region of a GmshMesh: its tag, name ("" when unnamed), tets and their volume.
struct MeshRegion {
  int tag = 0;
  std::string name;
  size_t tets = 0;
  double volume = 0.0;
};

/// Parses a Gmsh `.msh` file held in memory: format 2.2 (also 2.0, 2.1) or 4.1, ASCII or
/// binary (little-endian, as Gmsh writes it). Sections other than $MeshFormat,
/// $PhysicalNames, $Entities, $Nodes, $Elements, $NodeData and $ElementData are skipped. Throws
/// std::runtime_error "source:line: ..." (ASCII) or "source: byte N: ..." (binary) naming
/// what is wrong; every count is checked against the bytes left before allocating.
GmshMesh parseGmsh(std::string_view bytes, const std::string& source);

/// Parses a Medit `.mesh` file (ASCII) held in memory: Vertices, Tetrahedra, Hexahedra,
/// Prisms, Pyramids (and the surface and auxiliary keywords, skipped). Errors as above.
GmshMesh parseMedit(std::string_view bytes, const std::string& source);

/// True for the extensions readGmshFile() reads: `.msh` and `.mesh`.
bool isGmshOrMeditPath(const std::string& path);

/// Reads `path` as Gmsh (`.msh`) or Medit (`.mesh`), by extension.
GmshMesh readGmshFile(const std::string& path);

/// The regions of `mesh`, ascending by tag, with their tet counts and volumes.
std::vector<MeshRegion> meshRegions(const GmshMesh& mesh);

/// Builds a TetMesh with the scalar picked by `field` among the node and element data, and
/// `cellToPoint` (meshFromArrays() of io/point_fields.h; "" = the first $NodeData, else the
/// first $ElementData, a constant 0 when there is none). Errors start with `source`.
TetMesh gmshToTetMesh(GmshMesh mesh, const std::string& field, const std::string& source,
                      bool cellToPoint = false);

/// readGmshFile() then gmshToTetMesh().
TetMesh readGmshMesh(const std::string& path, const std::string& field, bool cellToPoint = false);

}  // namespace tet
