// SPDX-License-Identifier: AGPL-3.0-or-later
#include "io/tetgen_files.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "io/mesh_reader.h"
#include "io/mesh_writer.h"
#include "mesh/grid.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

fs::path scratchDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tetrender_tetgen_files_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// The error message parseTetGen throws, or "" when it does not throw.
std::string parseError(const std::string& node, const std::string& ele,
                       const std::string& face = "") {
  try {
    parseTetGen(node, ele, face, "m.node", "m.ele", "m.face");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

const std::string kTetNode = "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n";
const std::string kTetEle = "1 4 0\n0 0 1 2 3\n";

TEST(TetGenFiles, WriteThenReadGivesTheSameMesh) {
  const GridDims dims{3, 4, 2};
  auto points = regularGridPoints(dims, {0.1, -2.0, 3.0}, {0.3, 1.0 / 3.0, 2.5});
  std::vector<double> scalars(points.size());
  for (size_t i = 0; i < scalars.size(); ++i) scalars[i] = std::sin(double(i)) * 1e-7 + i;
  const TetMesh mesh = gridToTetMesh(dims, points, scalars, GridSplit::kAlt5, "density");
  const fs::path dir = scratchDir("roundtrip");
  writeMesh((dir / "grid.node").string(), mesh);
  ASSERT_TRUE(fs::exists(dir / "grid.ele"));
  const TetMesh back = readMesh((dir / "grid.node").string(), MeshReadOptions{});
  ASSERT_EQ(back.vertexCount(), mesh.vertexCount());
  ASSERT_EQ(back.tetCount(), mesh.tetCount());
  for (size_t i = 0; i < mesh.vertexCount(); ++i) {
    EXPECT_EQ(back.positions()[i], mesh.positions()[i]) << "vertex " << i;
    EXPECT_EQ(back.scalars()[i], mesh.scalars()[i]) << "vertex " << i;
  }
  for (size_t t = 0; t < mesh.tetCount(); ++t) EXPECT_EQ(back.tets()[t], mesh.tets()[t]);
  EXPECT_EQ(back.reorientedCount(), 0u);
}

TEST(TetGenFiles, WriterAddsExtraFieldsAsFurtherAttributes) {
  const TetMesh mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2, 3}}, {1, 2, 3, 4});
  const fs::path dir = scratchDir("extra");
  writeTetGen((dir / "t.node").string(), mesh, {{"twice", 1, {2, 4, 6, 8}}});
  const TetGenFiles files = readTetGenFiles((dir / "t.node").string());
  ASSERT_EQ(files.fields.size(), 2u);
  EXPECT_EQ(files.fields[1].values, (std::vector<double>{2, 4, 6, 8}));
  EXPECT_EQ(readTetGenMesh((dir / "t.node").string(), "attribute1").scalars()[3], 8.0);
}

TEST(TetGenFiles, OneBasedFilesAreDetectedFromTheFirstNumber) {
  const auto files = parseTetGen("4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n",
                                 "1 4 0\n1 4 3 2 1\n", "", "a.node", "a.ele", "");
  EXPECT_EQ(files.firstIndex, 1);
  EXPECT_EQ(files.tets[0], (Tet{3, 2, 1, 0}));
  EXPECT_EQ(files.points[3], glm::dvec3(0, 0, 1));
}

TEST(TetGenFiles, CommentsAndBlankLinesAreSkipped) {
  const auto files =
      parseTetGen("# a tet\n\n4 3 0 0  # header\n0 0 0 0\n\n1 1 0 0\n# gap\n2 0 1 0\n3 0 0 1\n",
                  "# ele\n1 4 0\n\n0 0 1 2 3 # the only one\n", "", "a.node", "a.ele", "");
  EXPECT_EQ(files.points.size(), 4u);
  EXPECT_EQ(files.tets.size(), 1u);
}

TEST(TetGenFiles, AttributesBecomeNamedFieldsAndTheFirstIsTheDefault) {
  const std::string node =
      "4 3 2 1\n0 0 0 0 10 -1 5\n1 1 0 0 11 -2 0\n2 0 1 0 12 -3 0\n"
      "3 0 0 1 13 -4 7\n";
  const auto files = parseTetGen(node, kTetEle, "", "a.node", "a.ele", "");
  ASSERT_EQ(files.fields.size(), 3u);
  EXPECT_EQ(files.fields[0].name, "attribute0");
  EXPECT_EQ(files.fields[1].name, "attribute1");
  EXPECT_EQ(files.fields[2].name, "boundary_marker");
  EXPECT_EQ(files.fields[2].values, (std::vector<double>{5, 0, 0, 7}));
  EXPECT_EQ(tetGenToMesh(files, "", "a").scalars(), (std::vector<double>{10, 11, 12, 13}));
  const TetMesh second = tetGenToMesh(files, "attribute1", "a");
  EXPECT_EQ(second.scalars(), (std::vector<double>{-1, -2, -3, -4}));
  EXPECT_EQ(second.scalarName(), "attribute1");
}

TEST(TetGenFiles, FaceFileIsReadWhenPresent) {
  const auto files =
      parseTetGen(kTetNode, kTetEle, "2 1\n0 0 1 2 -1\n1 0 1 3 -1\n", "a.node", "a.ele", "a.face");
  ASSERT_EQ(files.faces.size(), 2u);
  EXPECT_EQ(files.faces[1], (std::array<uint32_t, 3>{0, 1, 3}));
}

TEST(TetGenFiles, TenNodeTetsUseTheirFirstFourCorners) {
  const auto files = parseTetGen(kTetNode, "1 10 0\n0 0 1 2 3 0 0 0 0 0 0\n", "", "a", "b", "");
  EXPECT_EQ(files.tets[0], (Tet{0, 1, 2, 3}));
}

TEST(TetGenFilesBadInput, TruncatedNodeFileNamesFileAndLine) {
  // Too short for its header: caught by the size check before anything is allocated …
  const std::string e = parseError("4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n", kTetEle);
  EXPECT_NE(e.find("m.node:1: header says 4 points"), std::string::npos) << e;
  // … or, when comments make up the bytes, at the end of the data.
  const std::string c =
      parseError("4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n# a long comment ......\n", kTetEle);
  EXPECT_NE(c.find("m.node:5: unexpected end of file, expected point 3"), std::string::npos) << c;
}

TEST(TetGenFilesBadInput, ShortRecordNamesTheLine) {
  const std::string e = parseError("4 3 0 0\n0 0 0 0\n1 1 0\n2 0 1 0\n3 0 0 1\n####\n", kTetEle);
  EXPECT_NE(e.find("m.node:3:"), std::string::npos) << e;
}

TEST(TetGenFilesBadInput, MoreRecordsThanTheHeaderSays) {
  EXPECT_NE(parseError(kTetNode + "4 1 1 1\n", kTetEle).find("more points than the header's 4"),
            std::string::npos);
  EXPECT_NE(parseError(kTetNode, "1 4 0\n0 0 1 2 3\n1 0 1 2 3\n").find("m.ele:3:"),
            std::string::npos);
}

TEST(TetGenFilesBadInput, IndexOutOfRangeOrNegative) {
  const std::string high = parseError(kTetNode, "1 4 0\n0 0 1 2 4\n");
  EXPECT_NE(high.find("m.ele:2: node 4 is out of range"), std::string::npos) << high;
  const std::string negative = parseError(kTetNode, "1 4 0\n0 0 -1 2 3\n");
  EXPECT_NE(negative.find("node -1 is out of range"), std::string::npos) << negative;
  const std::string face = parseError(kTetNode, kTetEle, "1 0\n0 0 1 9\n");
  EXPECT_NE(face.find("m.face:2:"), std::string::npos) << face;
  EXPECT_NE(parseError(kTetNode, "-1 4 0\n").find("tetrahedron count -1 is out of range"),
            std::string::npos);
}

TEST(TetGenFilesBadInput, NonFiniteCoordinates) {
  for (const char* bad : {"nan", "inf", "-inf", "1e999"}) {
    const std::string e =
        parseError("4 3 0 0\n0 0 0 0\n1 1 " + std::string(bad) + " 0\n2 0 1 0\n3 0 0 1\n", kTetEle);
    EXPECT_NE(e.find("m.node:3: y is"), std::string::npos) << bad << ": " << e;
  }
}

TEST(TetGenFilesBadInput, HeaderClaimingMorePointsThanTheFileHoldsFailsAtOnce) {
  const auto start = std::chrono::steady_clock::now();
  const std::string e = parseError("4000000000 3 0 0\n0 0 0 0\n", kTetEle);
  EXPECT_NE(e.find("m.node:1: header says 4000000000 points"), std::string::npos) << e;
  const std::string huge = parseError("1000000000000 3 0 0\n0 0 0 0\n", kTetEle);
  EXPECT_NE(huge.find("m.node:1: point count 1000000000000 is out of range"), std::string::npos)
      << huge;
  const std::string ele = parseError(kTetNode, "4000000000 4 0\n0 0 1 2 3\n");
  EXPECT_NE(ele.find("header says 4000000000 tetrahedra"), std::string::npos) << ele;
  // Not a timing test of speed: a lying header must not be allocated, which would take
  // many seconds (or fail) for 1e12 points.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST(TetGenFilesBadInput, PointNumbersMustRunConsecutively) {
  const std::string e = parseError("4 3 0 0\n0 0 0 0\n1 1 0 0\n3 0 1 0\n4 0 0 1\n", kTetEle);
  EXPECT_NE(e.find("m.node:4: point number 3, expected 2"), std::string::npos) << e;
}

TEST(TetGenFilesBadInput, MalformedNumbersAndDimensions) {
  EXPECT_NE(parseError("4 2 0 0\n", kTetEle).find("dimension 2"), std::string::npos);
  EXPECT_NE(parseError("4 3 0 0\n0 0 0 x\n" + std::string(40, '#'), kTetEle)
                .find("z 'x' is not a number"),
            std::string::npos);
  EXPECT_NE(parseError("", kTetEle).find("unexpected end of file"), std::string::npos);
  EXPECT_NE(parseError(kTetNode, "1 5 0\n").find("nodes per tetrahedron must be 4 or 10"),
            std::string::npos);
}

TEST(TetGenFilesBadInput, MissingEleFileIsNamed) {
  const fs::path dir = scratchDir("missing");
  writeText(dir / "lonely.node", kTetNode);
  try {
    readTetGenFiles((dir / "lonely.node").string());
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no lonely.ele beside it"), std::string::npos);
  }
}

}  // namespace
}  // namespace tet
