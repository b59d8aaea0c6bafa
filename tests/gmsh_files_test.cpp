// SPDX-License-Identifier: AGPL-3.0-or-later
// The Gmsh .msh / Medit .mesh reader against files written at test time by the gmsh
// program (Debian's gmsh), by Gmsh's library (libgmsh-dev: node data) and by meshio
// (python3-meshio: hexahedra, prisms, pyramids, point data), cross-checked with Gmsh's
// own reader (volumes from its Jacobians, element counts, node data by tag), with the VTK
// reader on the same mesh, and with analytic volumes and fields. Then hostile files.
#include "io/gmsh_files.h"

#include <gmsh.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "io/mesh_reader.h"
#include "io/vtk_xml.h"
#include "test_paths.h"
#include "test_support.h"

namespace fs = std::filesystem;

// libgmsh 4.8 leaks a few bytes per prism basis it builds (ClosureGen::getFaceClosurePrism,
// seen by LeakSanitizer in the sanitizer build): its leaks, not ours, are suppressed. The
// hook is read by LeakSanitizer only; other builds ignore it.
extern "C" const char* __lsan_default_suppressions() { return "leak:libgmsh.so\n"; }

namespace tet {
namespace {

fs::path dir() { return testing::scratchDir("gmsh_files_test_"); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
}

// Runs `command` with its output into `log`; the exit status.
int run(const std::string& command, const fs::path& log) {
  const int status = std::system((command + " >'" + log.string() + "' 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The gmsh program's output formats: file suffix, and the .geo lines that save one (the
// options of `gmsh -format msh22|msh41|mesh [-bin]`). One gmsh run saves all five.
const std::vector<std::pair<std::string, std::string>> kFormats = {
    {"22.msh", "Mesh.MshFileVersion = 2.2; Mesh.Binary = 0;"},
    {"22b.msh", "Mesh.MshFileVersion = 2.2; Mesh.Binary = 1;"},
    {"41.msh", "Mesh.MshFileVersion = 4.1; Mesh.Binary = 0;"},
    {"41b.msh", "Mesh.MshFileVersion = 4.1; Mesh.Binary = 1;"},
    {".mesh", ""}};

// Two boxes sharing the face x = 1: [0,1]x[0,2]x[0,3] (volume 6) and [1,3]x[0,2]x[0,3]
// (volume 12), physical volumes 7 "left" and 8 "right"; tetrahedra.
const char* kTwoBoxes = R"(SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 2, 3};
Box(2) = {1, 0, 0, 2, 2, 3};
BooleanFragments{ Volume{1}; Delete; }{ Volume{2}; Delete; }
Physical Volume("left", 7) = {1};
Physical Volume("right", 8) = {2};
Mesh.MeshSizeMax = 0.6;
)";

// The unit square extruded to height 2 in 3 layers: 3x3x3 hexahedra (recombined).
const char* kHexes = R"(Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0};
Point(4) = {0, 1, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Transfinite Curve{1:4} = 4; Transfinite Surface{1}; Recombine Surface{1};
Extrude {0, 0, 2} { Surface{1}; Layers{3}; Recombine; }
)";

// The same square meshed with triangles and extruded in layers: prisms.
const char* kPrisms = R"(Point(1) = {0, 0, 0, 0.3}; Point(2) = {1, 0, 0, 0.3};
Point(3) = {1, 1, 0, 0.3}; Point(4) = {0, 1, 0, 0.3};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Extrude {0, 0, 2} { Surface{1}; Layers{4}; Recombine; }
)";

struct Generated {
  std::string error;  // empty when every file was written
};

// Writes NAME.geo, meshes it in 3-D and saves NAME22.msh … NAME.mesh, in one gmsh run.
Generated meshWithGmsh(const std::string& name, const char* geo) {
  const fs::path geoPath = dir() / (name + ".geo");
  std::string script = std::string(geo) + "Mesh 3;\n";
  for (const auto& [suffix, options] : kFormats)
    script += options + " Save \"" + (dir() / (name + suffix)).string() + "\";\n";
  spit(geoPath, script);
  const fs::path log = dir() / (name + ".log");
  if (run("gmsh -v 2 -parse_and_exit '" + geoPath.string() + "'", log) != 0)
    return {"gmsh on " + name + ".geo failed:\n" + slurp(log)};
  for (const auto& [suffix, options] : kFormats)
    if (!fs::exists(dir() / (name + suffix)))
      return {"gmsh did not write " + name + suffix + ":\n" + slurp(log)};
  return {};
}

// What Gmsh's own reader finds in a .msh file: 3-D element count, total volume from the
// Jacobian determinants at Gauss points, and node data by node tag (the first view).
struct GmshView {
  size_t elements3d = 0;
  double volume = 0.0;
  std::map<std::size_t, glm::dvec3> nodes;
  std::map<std::size_t, std::vector<double>> data;
};

// One libgmsh session; finalised however it ends (libgmsh keeps global state).
struct GmshSession {
  GmshSession() {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
  }
  ~GmshSession() { gmsh::finalize(); }
};

double tetVolume(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                 const glm::dvec3& d) {
  return std::abs(glm::dot(b - a, glm::cross(c - a, d - a))) / 6.0;
}

GmshView readWithLibGmshSession(const fs::path& path) {
  GmshView out;
  gmsh::open(path.string());
  std::vector<std::size_t> tags;
  std::vector<double> coords, parametric;
  gmsh::model::mesh::getNodes(tags, coords, parametric);
  for (size_t i = 0; i < tags.size(); ++i)
    out.nodes[tags[i]] = {coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]};
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> elementTags, nodeTags;
  gmsh::model::mesh::getElements(types, elementTags, nodeTags, 3);
  for (size_t k = 0; k < types.size(); ++k) {
    out.elements3d += elementTags[k].size();
    if (types[k] == 7) {
      // Pyramids: Gmsh's Gauss rule is not exact for their rational map, so their volume
      // is summed here from Gmsh's own connectivity (two tets on the planar base).
      const auto& v = nodeTags[k];
      for (size_t e = 0; e + 4 < v.size(); e += 5) {
        const auto p = [&](size_t i) { return out.nodes.at(v[e + i]); };
        out.volume += tetVolume(p(0), p(1), p(2), p(4)) + tetVolume(p(0), p(2), p(3), p(4));
      }
      continue;
    }
    std::vector<double> local, weights, jacobians, determinants, points;
    gmsh::model::mesh::getIntegrationPoints(types[k], "Gauss4", local, weights);
    gmsh::model::mesh::getJacobians(types[k], local, jacobians, determinants, points);
    for (size_t i = 0; i < determinants.size(); ++i)
      out.volume += std::abs(determinants[i]) * weights[i % weights.size()];
  }
  std::vector<int> views;
  gmsh::view::getTags(views);
  if (!views.empty()) {
    std::string type;
    std::vector<std::size_t> dataTags;
    std::vector<std::vector<double>> data;
    double time = 0;
    int components = 0;
    gmsh::view::getModelData(views[0], 0, type, dataTags, data, time, components);
    for (size_t i = 0; i < dataTags.size(); ++i) out.data[dataTags[i]] = data[i];
  }
  return out;
}

GmshView readWithLibGmsh(const fs::path& path) {
  const GmshSession session;
  try {
    return readWithLibGmshSession(path);
  } catch (const std::string& e) {  // libgmsh throws its messages as std::string
    throw std::runtime_error("libgmsh on " + path.string() + ": " + e);
  }
}

// Writes Gmsh view `view` as PREFIX{22,22b,41,41b}.msh: versions 2.2 and 4.1, ASCII and binary.
void writeInEveryVariant(int view, const std::string& prefix) {
  for (const auto& [suffix, version, binary] : {std::tuple{"22.msh", 2.2, 0},
                                                {"22b.msh", 2.2, 1},
                                                {"41.msh", 4.1, 0},
                                                {"41b.msh", 4.1, 1}}) {
    gmsh::option::setNumber("Mesh.MshFileVersion", version);
    gmsh::option::setNumber("Mesh.Binary", binary);
    gmsh::view::write(view, (dir() / (prefix + suffix)).string());
  }
}

// Gmsh's library writes the two-boxes mesh with a node data view "pressure" = x + 10y +
// 100z in the four .msh variants (nodes_{22,22b,41,41b}.msh).
Generated writeNodeDataWithLibGmsh() {
  const GmshSession session;
  try {
    gmsh::open((dir() / "boxes41.msh").string());
    std::vector<std::size_t> tags;
    std::vector<double> coords, parametric;
    gmsh::model::mesh::getNodes(tags, coords, parametric);
    std::vector<double> values(tags.size());
    for (size_t i = 0; i < tags.size(); ++i)
      values[i] = coords[3 * i] + 10 * coords[3 * i + 1] + 100 * coords[3 * i + 2];
    const int view = gmsh::view::add("pressure");
    std::vector<std::string> models;
    gmsh::model::list(models);
    gmsh::view::addHomogeneousModelData(view, 0, models[0], "NodeData", tags, values);
    writeInEveryVariant(view, "nodes");
  } catch (const std::string& e) {
    return {"libgmsh: " + e};
  }
  return {};
}

// Gmsh's library writes the hexahedra mesh with an element data view "density" = 0.25 × the
// element's tag on every 3-D element, in the four .msh variants (cells_{22,22b,41,41b}.msh).
Generated writeElementDataWithLibGmsh() {
  const GmshSession session;
  try {
    gmsh::open((dir() / "hexes41.msh").string());
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> elementTags, nodeTags;
    gmsh::model::mesh::getElements(types, elementTags, nodeTags, 3);
    std::vector<std::size_t> tags;
    for (const auto& block : elementTags) tags.insert(tags.end(), block.begin(), block.end());
    std::vector<double> values;
    for (const std::size_t tag : tags) values.push_back(0.25 * double(tag));
    const int view = gmsh::view::add("density");
    std::vector<std::string> models;
    gmsh::model::list(models);
    gmsh::view::addHomogeneousModelData(view, 0, models[0], "ElementData", tags, values);
    writeInEveryVariant(view, "cells");
  } catch (const std::string& e) {
    return {"libgmsh: " + e};
  }
  return {};
}

// The tets of a mesh as sorted vertex quadruples of positions, sorted: equal for two
// readers that found the same tetrahedra whatever their vertex numbering and orientation.
std::vector<std::array<std::array<double, 3>, 4>> tetSet(const TetMesh& mesh) {
  std::vector<std::array<std::array<double, 3>, 4>> out;
  for (const Tet& t : mesh.tets()) {
    std::array<std::array<double, 3>, 4> q;
    for (int k = 0; k < 4; ++k) {
      // Rounded: ASCII files hold 16 digits, binary files every bit.
      const glm::dvec3& p = mesh.positions()[t[k]];
      q[k] = {std::round(p.x * 1e9), std::round(p.y * 1e9), std::round(p.z * 1e9)};
    }
    std::sort(q.begin(), q.end());
    out.push_back(q);
  }
  std::sort(out.begin(), out.end());
  return out;
}

class GmshFilesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    s_error = meshWithGmsh("boxes", kTwoBoxes).error;
    if (s_error.empty()) s_error = meshWithGmsh("hexes", kHexes).error;
    if (s_error.empty()) s_error = meshWithGmsh("prisms", kPrisms).error;
    if (s_error.empty()) s_error = writeNodeDataWithLibGmsh().error;
    if (s_error.empty()) s_error = writeElementDataWithLibGmsh().error;
    if (s_error.empty() && run("/usr/bin/python3 '" + std::string(TET_SOURCE_DIR) +
                                   "/tests/write_with_meshio.py' '" + dir().string() + "'",
                               dir() / "meshio.log") != 0)
      s_error = "tests/write_with_meshio.py failed:\n" + slurp(dir() / "meshio.log");
  }
  void SetUp() override { ASSERT_TRUE(s_error.empty()) << s_error; }

  static std::string s_error;
};
std::string GmshFilesTest::s_error;

TEST_F(GmshFilesTest, TwoBoxesGiveTheSameMeshInEveryFormat) {
  const GmshMesh reference = readGmshFile((dir() / "boxes22.msh").string());
  ASSERT_GT(reference.tets.size(), 100u);
  for (const auto& [suffix, options] : kFormats) {
    SCOPED_TRACE(suffix);
    const std::string path = (dir() / ("boxes" + suffix)).string();
    const GmshMesh m = readGmshFile(path);
    ASSERT_EQ(m.points.size(), reference.points.size());
    for (size_t i = 0; i < m.points.size(); ++i)  // .msh: 16 digits, .mesh 14, binary every bit
      EXPECT_LT(glm::length(m.points[i] - reference.points[i]), 1e-12) << "point " << i;
    EXPECT_EQ(m.tets, reference.tets);
    EXPECT_EQ(m.cellCount, m.tets.size());  // tetrahedra only
    const std::vector<MeshRegion> regions = meshRegions(m);
    ASSERT_EQ(regions.size(), 2u);
    // gmsh writes the physical tags into .msh, the elementary (volume) tags into .mesh.
    EXPECT_EQ(regions[0].tag, suffix == ".mesh" ? 1 : 7);
    EXPECT_EQ(regions[1].tag, suffix == ".mesh" ? 2 : 8);
    EXPECT_NEAR(regions[0].volume, 6.0, 1e-12);  // planar faces: the tets tile the boxes
    EXPECT_NEAR(regions[1].volume, 12.0, 1e-12);
    if (suffix != ".mesh") {  // Medit has no names
      EXPECT_EQ(regions[0].name, "left");
      EXPECT_EQ(regions[1].name, "right");
    }
    const TetMesh mesh = readMesh(path, {});
    EXPECT_NEAR(mesh.totalVolume(), 18.0, 1e-11);
    EXPECT_TRUE(mesh.reorientedTets().empty()) << "Gmsh writes positive tets";
    EXPECT_EQ(mesh.scalarName(), "zero");
  }
}

TEST_F(GmshFilesTest, AgreesWithGmshsOwnReader) {
  for (const std::string name : {"boxes22.msh", "boxes22b.msh", "boxes41.msh", "boxes41b.msh",
                                 "hexes22.msh", "hexes41b.msh", "prisms22b.msh", "prisms41.msh",
                                 "mixed22.msh", "mixed22b.msh", "mixed41.msh", "mixed41b.msh"}) {
    SCOPED_TRACE(name);
    const GmshView gmsh = readWithLibGmsh(dir() / name);
    const GmshMesh ours = readGmshFile((dir() / name).string());
    EXPECT_EQ(ours.cellCount, gmsh.elements3d);
    ASSERT_EQ(ours.points.size(), gmsh.nodes.size());
    for (size_t i = 0; i < ours.points.size(); ++i)
      EXPECT_TRUE(ours.points[i] == gmsh.nodes.at(ours.nodeTags[i])) << "node " << ours.nodeTags[i];
    double volume = 0.0;
    for (const MeshRegion& r : meshRegions(ours)) volume += r.volume;
    EXPECT_NEAR(volume, gmsh.volume, 1e-9 * gmsh.volume);
  }
}

TEST_F(GmshFilesTest, HexahedraAndPrismsSplitConformingly) {
  for (const std::string name : {"hexes", "prisms"}) {
    std::vector<std::array<std::array<double, 3>, 4>> first;
    for (const auto& [suffix, options] : kFormats) {
      if (name == "prisms" && suffix == ".mesh") continue;  // gmsh's Medit writer drops prisms
      SCOPED_TRACE(name + suffix);
      const std::string path = (dir() / (name + suffix)).string();
      const GmshMesh file = readGmshFile(path);
      if (name == "hexes") {
        EXPECT_EQ(file.cellCount, 27u);
      }
      EXPECT_EQ(file.tets.size(), file.cellCount * (name == "hexes" ? 6 : 3));
      const TetMesh mesh = gmshToTetMesh(file, "", path);
      EXPECT_NEAR(mesh.totalVolume(), 2.0, 1e-12);
      EXPECT_TRUE(mesh.reorientedTets().empty()) << "positive cells give positive tets";
      // Conforming: every face is in one tet (boundary) or two (interior).
      size_t boundary = 0;
      for (const auto& [face, use] : testing::faceUse(mesh.tets())) {
        EXPECT_LE(use, 2);
        boundary += use == 1;
      }
      EXPECT_GT(boundary, 0u);
      if (first.empty()) first = tetSet(mesh);
      EXPECT_TRUE(tetSet(mesh) == first) << "every format gives the same tetrahedra";
    }
  }
}

TEST_F(GmshFilesTest, NodeDataWrittenByGmshsLibrary) {
  for (const std::string suffix : {"22.msh", "22b.msh", "41.msh", "41b.msh"}) {
    SCOPED_TRACE(suffix);
    const fs::path path = dir() / ("nodes" + suffix);
    const GmshMesh file = readGmshFile(path.string());
    ASSERT_EQ(file.fields.size(), 1u);
    EXPECT_EQ(file.fields[0].name, "pressure");
    const TetMesh mesh = readMesh(path.string(), {});
    EXPECT_EQ(mesh.scalarName(), "pressure");
    for (size_t i = 0; i < mesh.vertexCount(); ++i) {
      const glm::dvec3 p = mesh.positions()[i];
      EXPECT_NEAR(mesh.scalars()[i], p.x + 10 * p.y + 100 * p.z, 1e-12) << "node " << i;
    }
    const GmshView gmsh = readWithLibGmsh(path);
    ASSERT_EQ(gmsh.data.size(), file.points.size());
    for (size_t i = 0; i < file.points.size(); ++i)
      EXPECT_EQ(gmsh.data.at(file.nodeTags[i]).at(0), file.fields[0].values[i]);
  }
}

// $ElementData as Gmsh writes it: each hexahedron's value (0.25 × its tag) on its six tets.
TEST_F(GmshFilesTest, ElementDataWrittenByGmshsLibrary) {
  for (const std::string suffix : {"22.msh", "22b.msh", "41.msh", "41b.msh"}) {
    SCOPED_TRACE(suffix);
    const fs::path path = dir() / ("cells" + suffix);
    const GmshMesh file = readGmshFile(path.string());
    ASSERT_EQ(file.cellFields.size(), 1u);
    EXPECT_EQ(file.cellFields[0].name, "density");
    ASSERT_EQ(file.cellCount, 27u);
    const TetMesh mesh = readMesh(path.string(), {});
    ASSERT_TRUE(mesh.cellData());
    EXPECT_EQ(mesh.scalarName(), "density");
    ASSERT_EQ(mesh.tetCount(), 6u * 27u);
    for (size_t t = 0; t < mesh.tetCount(); ++t)
      ASSERT_EQ(mesh.cellScalars()[t], 0.25 * double(file.cellTags[file.tetCell[t]])) << t;
  }
}

TEST_F(GmshFilesTest, MeshioMixedCellsMatchTheVtkReader) {
  const TetMesh vtk = readMesh((dir() / "mixed.vtu").string(), {});
  const auto expected = tetSet(vtk);
  ASSERT_EQ(expected.size(), 4 * 6 + 4 * 3 + 6 * 2 + 6 + 1u);
  for (const std::string name :
       {"mixed22.msh", "mixed22b.msh", "mixed41.msh", "mixed41b.msh", "mixed.mesh"}) {
    SCOPED_TRACE(name);
    const std::string path = (dir() / name).string();
    const GmshMesh file = readGmshFile(path);
    EXPECT_EQ(file.cellCount, 5 + 4 + 6 + 1u);
    const TetMesh mesh = gmshToTetMesh(file, "", path);
    if (name.find("41") == std::string::npos) {
      EXPECT_TRUE(tetSet(mesh) == expected);
    } else {
      // meshio's 4.1 writer orders the nodes by entity: other indices, so the conforming
      // split may pick other diagonals. It must still conform.
      for (const auto& [face, use] : testing::faceUse(mesh.tets())) EXPECT_LE(use, 2);
    }
    EXPECT_NEAR(mesh.totalVolume(), 1.0 + 1.0 / 6.0, 1e-12);
    EXPECT_TRUE(mesh.reorientedTets().empty());
    if (name == "mixed.mesh") {
      EXPECT_EQ(mesh.scalarName(), "zero");  // Medit files carry no point data
    } else {
      MeshReadOptions options;
      options.field = "temperature";
      const TetMesh temperature = readMesh(path, options);
      options.field = "velocity:1";
      const TetMesh vy = readMesh(path, options);
      for (size_t i = 0; i < mesh.vertexCount(); ++i) {
        const glm::dvec3 p = mesh.positions()[i];
        EXPECT_NEAR(temperature.scalars()[i], p.x + 2 * p.y + 3 * p.z, 1e-12);
        EXPECT_EQ(vy.scalars()[i], p.y);
      }
    }
    {
      const std::vector<MeshRegion> regions = meshRegions(file);
      ASSERT_EQ(regions.size(), 4u);
      EXPECT_NEAR(regions[0].volume, 5 * 0.125, 1e-12);
      EXPECT_NEAR(regions[1].volume, 2 * 0.125, 1e-12);
      EXPECT_NEAR(regions[2].volume, 0.125, 1e-12);
      EXPECT_NEAR(regions[3].volume, 1.0 / 6.0, 1e-12);
    }
  }
}

TEST_F(GmshFilesTest, NodeTagsNeedNotBeContiguous) {
  // Tags 10, 20, 30, 40 and a huge one: the sorted lookup, not a table of maxTag entries.
  const std::string text =
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n5\n10 0 0 0\n20 1 0 0\n30 0 1 0\n"
      "40 0 0 1\n9000000000000 1 1 1\n$EndNodes\n$Elements\n2\n1 4 2 5 1 10 20 30 40\n"
      "2 2 0 20 30 9000000000000\n$EndElements\n";
  const GmshMesh m = parseGmsh(text, "sparse.msh");
  ASSERT_EQ(m.tets.size(), 1u);
  EXPECT_EQ(m.tets[0], (Tet{0, 1, 2, 3}));
  EXPECT_EQ(m.tetRegion[0], 5);
  EXPECT_EQ(m.nodeTags.back(), 9000000000000u);
}

// Each hostile variant must fail with one line that names the file.
void expectOneLineError(const fs::path& path, const std::string& bytes, const std::string& what) {
  spit(path, bytes);
  try {
    (void)readMesh(path.string(), {});
    ADD_FAILURE() << what << ": no error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path.string(), 0), 0u) << what << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << what << ": " << message;
  }
}

std::string replaceFirst(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// The line after `marker` (a section name) replaced by `line`.
std::string replaceLineAfter(std::string s, const std::string& marker, const std::string& line) {
  const size_t start = s.find(marker + "\n") + marker.size() + 1;
  const size_t end = s.find('\n', start);
  return s.replace(start, end - start, line);
}

TEST_F(GmshFilesTest, HostileFilesGiveOneLineErrors) {
  const fs::path bad = dir() / "hostile";
  fs::create_directories(bad);
  int n = 0;
  auto check = [&](const std::string& ext, const std::string& bytes, const std::string& what) {
    expectOneLineError(bad / ("case" + std::to_string(n++) + ext), bytes, what);
  };
  for (const auto& [suffix, options] : kFormats) {
    const std::string ext = fs::path(suffix).extension().string();
    const std::string good = slurp(dir() / ("boxes" + suffix));
    for (const double cut : {0.0, 0.01, 0.2, 0.5, 0.8, 0.95, 0.999})
      check(ext, good.substr(0, size_t(cut * double(good.size()))), suffix + " truncated");
  }
  const std::string a22 = slurp(dir() / "boxes22.msh");
  const std::string a41 = slurp(dir() / "boxes41.msh");
  const std::string b41 = slurp(dir() / "boxes41b.msh");
  const std::string b22 = slurp(dir() / "boxes22b.msh");
  const std::string medit = slurp(dir() / "boxes.mesh");
  const size_t nodes = readGmshFile((dir() / "boxes22.msh").string()).points.size();
  // Versions and headers.
  check(".msh", replaceFirst(a22, "2.2 0 8", "3.0 0 8"), "unknown version");
  check(".msh", replaceFirst(a41, "4.1 0 8", "4 0 8"), "version 4.0");
  check(".msh", replaceFirst(a22, "2.2 0 8", "2.2 0 4"), "data size 4 in 2.2");
  check(".msh", replaceFirst(b41, "4.1 1 8", "4.1 1 2"), "bad binary data size");
  check(".msh", "hello world\n", "not a .msh file");
  // Wrong counts, out-of-range tags, huge counts, NaN.
  check(".msh", replaceLineAfter(a22, "$Nodes", std::to_string(nodes + 1)), "one node too many");
  check(".msh", replaceLineAfter(a22, "$Nodes", std::to_string(nodes - 1)), "one node too few");
  check(".msh", replaceLineAfter(a22, "$Nodes", "999999999999"), "huge node count");
  check(".msh", replaceLineAfter(a22, "$Elements", "99999999999"), "huge element count");
  check(".msh", replaceLineAfter(a22, "$Nodes", "-5"), "negative node count");
  {
    std::string s = a22;
    const size_t at = s.find("\n", s.find("$Nodes\n") + 7) + 1;  // the first node's line
    s.replace(at, s.find('\n', at) - at, "1 nan 0 0");
    check(".msh", s, "NaN coordinate");
  }
  {
    std::string s = a22;  // the last element refers to a node that does not exist
    const size_t end = s.find("\n$EndElements");
    const size_t last = s.rfind(' ', end);
    s.replace(last + 1, end - last - 1, std::to_string(nodes + 1000));
    check(".msh", s, "node tag out of range");
  }
  check(".msh", replaceLineAfter(a41, "$Nodes", "1 99999999999 1 99999999999"),
        "4.1 huge node count");
  check(".msh", replaceLineAfter(a41, "$Elements", "1 2000000000 1 2000000000"),
        "4.1 huge element count (libgmsh aborts on this one)");
  check(".msh", replaceLineAfter(a41, "$Entities", "0 0 0 999999999999"), "4.1 huge entity count");
  {
    // Binary 4.1: the $Nodes header's node count (second size_t) set to 2^40.
    std::string s = b41;
    const size_t at = s.find("$Nodes\n") + 7;
    const uint64_t huge = uint64_t(1) << 40;
    std::memcpy(s.data() + at + 8, &huge, 8);
    check(".msh", s, "binary 4.1 huge node count");
    // The first node block's node count: more than the header's total.
    s = b41;
    const uint64_t more = 1000000;
    std::memcpy(s.data() + at + 32 + 12, &more, 8);
    check(".msh", s, "binary 4.1 block larger than the header");
    // A node coordinate NaN (first block: dim 0, one node: its tag, then x).
    s = b41;
    const double nan = std::nan("");
    std::memcpy(s.data() + at + 32 + 20 + 8, &nan, 8);
    check(".msh", s, "binary 4.1 NaN coordinate");
  }
  {
    // Binary 2.2: the endianness word, then an element block header with a huge count.
    std::string s = b22;
    const size_t one = s.find("2.2 1 8\n") + 8;
    const int32_t swapped = 0x01000000;
    std::memcpy(s.data() + one, &swapped, 4);
    check(".msh", s, "big-endian binary");
    s = b22;
    const size_t block = s.find('\n', s.find("$Elements\n") + 10) + 1;
    const int32_t huge = 2000000000;
    std::memcpy(s.data() + block + 4, &huge, 4);
    check(".msh", s, "binary 2.2 element block larger than the count");
    s = b22;
    const int32_t type = 99;
    std::memcpy(s.data() + block, &type, 4);
    check(".msh", s, "binary 2.2 unknown element type");
  }
  check(".msh", replaceFirst(a22, "$EndNodes", "$EndNode"), "misspelt end of section");
  check(".msh", replaceFirst(a22, "$Elements", "$Elementz"), "no $Elements");
  // Medit.
  check(".mesh", replaceFirst(medit, "Dimension\n 3", "Dimension\n 2"), "Medit 2-D");
  check(".mesh", replaceLineAfter(medit, "Vertices", "99999999999"), "Medit huge vertex count");
  check(".mesh", replaceLineAfter(medit, "Tetrahedra", "99999999999"), "Medit huge tet count");
  check(".mesh", replaceFirst(medit, "Tetrahedra", "Tetrahedrons"), "Medit unknown keyword");
  {
    std::string s = medit;
    const size_t at = s.find("\n", s.find("Tetrahedra\n") + 11) + 1;
    s.replace(at, s.find('\n', at) - at, "1 2 3 " + std::to_string(nodes + 7) + " 1");
    check(".mesh", s, "Medit vertex out of range");
    s.replace(at, s.find('\n', at) - at, "0 1 2 3 1");
    check(".mesh", s, "Medit vertex 0");
    s = medit;
    const size_t v = s.find("\n", s.find("Vertices\n") + 9) + 1;
    s.replace(v, s.find('\n', v) - v, "nan 0 0 1");
    check(".mesh", s, "Medit NaN coordinate");
  }
  // No 3-D cells at all: a triangle only.
  check(".msh",
        "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n3\n1 0 0 0\n2 1 0 0\n3 0 1 0\n$EndNodes\n"
        "$Elements\n1\n1 2 0 1 2 3\n$EndElements\n",
        "no 3-D cells");
  {
    // 20 000 nodes, then 3000 node data sections of one value each: filled out, 4.3 GB.
    std::ostringstream text;
    text << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n20000\n";
    for (int i = 1; i <= 20000; ++i) text << i << " " << i % 7 << " " << i % 11 << " " << i << "\n";
    text << "$EndNodes\n$Elements\n1\n1 4 0 1 2 3 4\n$EndElements\n";
    for (int k = 0; k < 3000; ++k)
      text << "$NodeData\n1\n\"f\"\n0\n3\n" << k << "\n9\n1\n1 0 0 0 0 0 0 0 0 0\n$EndNodeData\n";
    check(".msh", text.str(), "many sparse node data sections");
  }
  check(".msh",
        "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n1 0 0 0\n1 1 0 0\n$EndNodes\n"
        "$Elements\n0\n$EndElements\n",
        "duplicate node tag");
}

TEST_F(GmshFilesTest, CheckAndRenderFromTheCommandLine) {
  const fs::path log = dir() / "cli.log";
  const std::string exe = std::string("'") + TET_BINARY + "'";
  ASSERT_EQ(run(exe + " check '" + (dir() / "boxes41b.msh").string() + "'", log), 0) << slurp(log);
  const std::string report = slurp(log);
  EXPECT_NE(report.find("VALID"), std::string::npos) << report;
  EXPECT_NE(report.find("7 'left'"), std::string::npos) << report;
  EXPECT_NE(report.find("8 'right'"), std::string::npos) << report;
  ASSERT_EQ(run(exe + " check '" + (dir() / "boxes22.msh").string() + "' --json -", log), 0)
      << slurp(log);
  const std::string json = slurp(log);
  EXPECT_NE(json.find("\"regions\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"right\""), std::string::npos) << json;
  const fs::path image = dir() / "boxes.png";
  ASSERT_EQ(run(exe + " render '" + (dir() / "nodes41b.msh").string() +
                    "' --size 64x48 --threads 1 --out '" + image.string() + "' --quiet",
                log),
            0)
      << slurp(log);
  EXPECT_GT(fs::file_size(image), 100u);
  // A hostile file: exit non-zero, one line naming it, no image.
  const fs::path bad = dir() / "cli-bad.msh";
  spit(bad, replaceLineAfter(slurp(dir() / "boxes22.msh"), "$Nodes", "999999999999"));
  const fs::path noImage = dir() / "never.png";
  EXPECT_NE(run(exe + " render '" + bad.string() + "' --out '" + noImage.string() + "'", log), 0);
  const std::string message = slurp(log);
  EXPECT_NE(message.find(bad.string()), std::string::npos) << message;
  EXPECT_EQ(std::count(message.begin(), message.end(), '\n'), 1) << message;
  EXPECT_FALSE(fs::exists(noImage));
}

}  // namespace
}  // namespace tet
