// SPDX-License-Identifier: AGPL-3.0-or-later
// Cell data (issue 22): a scalar constant over each cell, read from every format that carries
// one, rendered exactly by every backend, and converted to point data as VTK does.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/gmsh_files.h"
#include "io/mesh_reader.h"
#include "io/point_fields.h"
#include "mesh/grid.h"
#include "render/renderer.h"
#include "render/segment_source.h"
#include "tetrender/scene.h"
#include "test_paths.h"
#include "test_support.h"

namespace tet {
namespace {

namespace fs = std::filesystem;

Image renderWith(const TetMesh& mesh, const CameraSpec& spec, const TransferFunction& tf,
                 BackendKind backend, double u, IntegratorKind kind = IntegratorKind::kExact) {
  const Camera camera(spec);
  const auto source = makeSegmentSource(backend, mesh, camera, tf);
  RenderSettings settings;
  settings.termination = 0.0;
  return render(camera, *source, makeIntegrator({kind, 3, u}, tf), settings);
}

// A regular grid's cells, each holding `value(cell)`, through the reader's own path.
TetMesh cellGrid(const GridDims& d, const glm::dvec3& spacing, GridSplit split,
                 double (*value)(size_t)) {
  MeshArrays arrays;
  arrays.points = regularGridPoints(d, {0, 0, 0}, spacing);
  arrays.tets = gridTets(d, split);
  arrays.cellCount = d.cellCount();
  for (size_t t = 0; t < arrays.tets.size(); ++t)
    arrays.tetCell.push_back(uint32_t(t / tetsPerCell(split)));
  PointField f{"c", 1, {}};
  for (size_t c = 0; c < arrays.cellCount; ++c) f.values.push_back(value(c));
  arrays.cellFields.push_back(f);
  return meshFromArrays(std::move(arrays), "", false, "grid");
}

fs::path writeText(const fs::path& dir, const std::string& name, const std::string& text) {
  return testing::writeFileIn(dir, name, text);
}

class CellDataBackends : public ::testing::TestWithParam<BackendKind> {};

// Every cell 0.5, opacity α(s) = 0.6·s: σ = 0.3/u everywhere inside, so A = 1 − exp(−σL) with
// L the chord through the box, and C = c(0.5)·A. (The mesh's per-vertex scalars are 0: a
// renderer that read them would show nothing.)
TEST_P(CellDataBackends, ConstantPerCellCubeGivesOneMinusExpSigmaL) {
  const TetMesh mesh = cellGrid({4, 4, 4}, {1.0 / 3, 1.0 / 3, 1.0 / 3}, GridSplit::kAlt5,
                                [](size_t) { return 0.5; });
  ASSERT_TRUE(mesh.cellData());
  EXPECT_EQ(mesh.scalarMin(), 0.5);
  EXPECT_EQ(mesh.scalarMax(), 0.5);
  const TransferFunction tf({{0, {1, 0, 0}}, {1, {0, 0.5, 1}}}, {{0, 0.0}, {1, 0.6}});
  const glm::dvec3 c = tf.color(0.5);
  const double u = 0.25, sigma = 0.3 / u;
  for (const glm::dvec3 eye : {glm::dvec3(-1.5, 2.2, 2.9), glm::dvec3(0.4, 0.6, 0.45)}) {
    CameraSpec spec;
    spec.eye = eye;  // the second eye is inside the cube
    spec.target = {0.5, 0.45, 0.55};
    spec.up = {0, 0, 1};
    spec.fovDeg = 60.0;
    spec.width = spec.height = 32;
    const Image image = renderWith(mesh, spec, tf, GetParam(), u);
    const Camera camera(spec);
    int hits = 0;
    for (int y = 0; y < 32; ++y) {
      for (int x = 0; x < 32; ++x) {
        const double chord = testing::boxChord(camera.pixelRay(x, y), mesh.bounds());
        const double a = 1.0 - std::exp(-sigma * chord);
        const float* px = image.pixel(x, y);
        ASSERT_NEAR(px[3], a, 2e-6) << x << "," << y;
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(px[k], c[k] * a, 2e-6) << x << "," << y;
        hits += chord > 0.0;
      }
    }
    EXPECT_GT(hits, 80);
  }
}

// Two hexahedra stacked along z, 0.2 below and 0.9 above, read from a legacy file's
// CELL_DATA; looked at along +z by an orthographic camera, every ray inside the footprint
// crosses 1 of each. Closed form: a_i = 1 − exp(−α(s_i)/u), C = c(s0)a0 + (1 − a0)c(s1)a1,
// A = 1 − (1 − a0)(1 − a1).
TEST_P(CellDataBackends, TwoCellSlabEqualsTheClosedForm) {
  const fs::path dir = testing::scratchDir("tet_cell_slab");
  const fs::path file = writeText(dir, "slab.vtk",
                                  "# vtk DataFile Version 3.0\ntwo cells\nASCII\n"
                                  "DATASET UNSTRUCTURED_GRID\nPOINTS 12 double\n"
                                  "0 0 0 1 0 0 1 1 0 0 1 0\n0 0 1 1 0 1 1 1 1 0 1 1\n"
                                  "0 0 2 1 0 2 1 1 2 0 1 2\nCELLS 2 18\n8 0 1 2 3 4 5 6 7\n"
                                  "8 4 5 6 7 8 9 10 11\nCELL_TYPES 2\n12\n12\nCELL_DATA 2\n"
                                  "SCALARS temperature double 1\nLOOKUP_TABLE default\n0.2\n0.9\n");
  const TetMesh mesh = readMesh(file.string(), {});
  ASSERT_TRUE(mesh.cellData());
  EXPECT_EQ(mesh.scalarName(), "temperature");
  ASSERT_EQ(mesh.tetCount(), 12u);
  const TransferFunction tf({{0, {1, 0, 0}}, {1, {0, 0, 1}}}, {{0, 0.0}, {1, 1.0}});
  const double u = 0.5;
  const double a0 = 1.0 - std::exp(-0.2 / u), a1 = 1.0 - std::exp(-0.9 / u);
  const glm::dvec3 c0 = tf.color(0.2), c1 = tf.color(0.9);
  const glm::dvec3 expect = c0 * a0 + (1.0 - a0) * c1 * a1;
  const double alpha = 1.0 - (1.0 - a0) * (1.0 - a1);
  CameraSpec spec;
  spec.eye = {0.5, 0.5, -1.0};
  spec.target = {0.5, 0.5, 0.0};
  spec.up = {0, 1, 0};
  spec.orthographic = true;
  spec.heightWorld = 1.5;
  spec.width = spec.height = 24;
  // A constant segment is exact for `samples` too (its colour is constant along it);
  // `preintegrated` interpolates its table between nodes (here off by 5e-6).
  for (const auto& [kind, tolerance] : {std::pair{IntegratorKind::kExact, 2e-6},
                                        {IntegratorKind::kSamples, 2e-6},
                                        {IntegratorKind::kPreintegrated, 2e-5}}) {
    SCOPED_TRACE(integratorName(kind));
    const Image image = renderWith(mesh, spec, tf, GetParam(), u, kind);
    const Camera camera(spec);
    int inside = 0;
    for (int y = 0; y < 24; ++y) {
      for (int x = 0; x < 24; ++x) {
        const glm::dvec3 o = camera.pixelRay(x, y).origin;
        const float* px = image.pixel(x, y);
        if (o.x < 0.01 || o.x > 0.99 || o.y < 0.01 || o.y > 0.99) {
          if (o.x < -0.01 || o.x > 1.01 || o.y < -0.01 || o.y > 1.01) {
            ASSERT_EQ(px[3], 0.0f);
          }
          continue;
        }
        ++inside;
        ASSERT_NEAR(px[3], alpha, tolerance) << x << "," << y;
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(px[k], expect[k], tolerance) << x << "," << y;
      }
    }
    EXPECT_GT(inside, 200);
  }
}

INSTANTIATE_TEST_SUITE_P(AllBackends, CellDataBackends, ::testing::ValuesIn(kAllBackends),
                         [](const auto& info) { return std::string(backendName(info.param)); });

// Files written by VTK itself (tests/write_cell_data_with_vtk.py, python3-vtk9, which
// scripts/install-deps.sh installs: no skip).
class VtkCellFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    s_dir = fs::temp_directory_path() / ("tet_vtk_cells_" + std::to_string(::getpid()));
    fs::create_directories(s_dir);
    const std::string command = "/usr/bin/python3 '" + std::string(TET_SOURCE_DIR) +
                                "/tests/write_cell_data_with_vtk.py' '" + s_dir.string() + "' >'" +
                                (s_dir / "helper.log").string() + "' 2>&1";
    s_status = std::system(command.c_str());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(s_dir, ec);
  }
  void SetUp() override {
    ASSERT_EQ(s_status, 0) << "tests/write_cell_data_with_vtk.py failed; see its log in " << s_dir;
  }
  static TetMesh read(const std::string& name, const std::string& field = "",
                      bool cellToPoint = false) {
    MeshReadOptions options;
    options.field = field;
    options.cellToPoint = cellToPoint;
    return readMesh((s_dir / name).string(), options);
  }
  static CameraSpec view(const TetMesh& mesh) {
    CameraSpec spec;
    const glm::dvec3 centre = 0.5 * (mesh.bounds().lo + mesh.bounds().hi);
    spec.target = centre;
    spec.eye = centre + glm::dvec3(2.5, -3.0, 4.0);
    spec.up = {0, 0, 1};
    spec.fovDeg = 40.0;
    spec.width = spec.height = 48;
    return spec;
  }
  static inline fs::path s_dir;
  static inline int s_status = -1;
};

TEST_F(VtkCellFiles, CellOnlyVtuAndVtkRenderTheSameNonBlankImage) {
  const TetMesh vtu = read("cells.vtu", "heat"), vtk = read("cells.vtk", "heat");
  ASSERT_TRUE(vtu.cellData());
  ASSERT_TRUE(vtk.cellData());
  EXPECT_EQ(vtu.scalarName(), "heat");
  EXPECT_EQ(vtu.cellScalars(), vtk.cellScalars());
  ASSERT_EQ(vtu.tetCount(), 6u * 120u);  // 120 voxels, 6 tets each
  // The file's value formula (write_cell_data_with_vtk.py), cell by cell.
  for (size_t t = 0; t < vtu.tetCount(); ++t) {
    const double c = double(t / 6);
    ASSERT_NEAR(vtu.cellScalars()[t], 0.5 + 0.45 * std::sin(0.7 * c + 0.3) * std::cos(0.11 * c),
                1e-15)
        << t;
  }
  const TransferFunction tf = TransferFunction::ramp(vtu.scalarMin(), vtu.scalarMax());
  const double u = vtu.bounds().diagonal() / 100.0;
  const Image a = renderWith(vtu, view(vtu), tf, BackendKind::kWalk, u);
  const Image b = renderWith(vtk, view(vtk), tf, BackendKind::kWalk, u);
  EXPECT_EQ(a.rgba, b.rgba);
  float peak = 0.0f;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) peak = std::max(peak, a.pixel(x, y)[3]);
  EXPECT_GT(peak, 0.3f);
}

// The three backends on cell data, and the same cells cut into tets three ways (voxels into 6,
// the structured grid's alt5 into 5, STRUCTURED_POINTS likewise): the field is the same
// piecewise constant, so the images agree up to rounding.
TEST_F(VtkCellFiles, BackendsAndTetrahedralisationsAgree) {
  const TetMesh vtu = read("cells.vtu", "heat");
  const TransferFunction tf = TransferFunction::ramp(vtu.scalarMin(), vtu.scalarMax());
  const double u = vtu.bounds().diagonal() / 100.0;
  const Image ref = renderWith(vtu, view(vtu), tf, BackendKind::kProjection, u);
  for (const BackendKind backend : {BackendKind::kBvh, BackendKind::kWalk})
    EXPECT_TRUE(testing::imagesWithin(renderWith(vtu, view(vtu), tf, backend, u), ref, 1e-5, 1e-6))
        << backendName(backend);
  for (const char* name : {"cells.vts", "cells_image.vtk"}) {
    const TetMesh grid = read(name, "heat");
    ASSERT_TRUE(grid.cellData()) << name;
    EXPECT_EQ(grid.tetCount(), 5u * 120u) << name;
    for (const BackendKind backend : kAllBackends)
      EXPECT_TRUE(
          testing::imagesWithin(renderWith(grid, view(grid), tf, backend, u), ref, 1e-5, 1e-6))
          << name << " " << backendName(backend);
  }
}

// --cell-to-point against VTK's vtkCellDataToPointData of the same file: a scalar, a
// component and the magnitude of the converted vectors, on the unstructured and the
// structured readings (points in the same order).
TEST_F(VtkCellFiles, CellToPointEqualsVtksConversion) {
  for (const char* field : {"heat", "flow:1", "flow:z", "flow"}) {
    const TetMesh vtk = read("cells_ctp.vtu", field);
    ASSERT_FALSE(vtk.cellData());
    for (const char* name : {"cells.vtu", "cells.vtk", "cells.vts", "cells_image.vtk"}) {
      const TetMesh ours = read(name, field, true);
      ASSERT_FALSE(ours.cellData()) << name;
      ASSERT_EQ(ours.vertexCount(), vtk.vertexCount()) << name;
      for (size_t v = 0; v < ours.vertexCount(); ++v) {
        // (cells.vts holds its points as VTK's image-to-point-set wrote them: Float32.)
        ASSERT_LT(glm::length(ours.positions()[v] - vtk.positions()[v]), 1e-6) << name << v;
        ASSERT_NEAR(ours.scalars()[v], vtk.scalars()[v], 1e-12) << name << " " << field << " " << v;
      }
    }
  }
}

TEST_F(VtkCellFiles, ComponentsOfACellVector) {
  const TetMesh y = read("cells.vtu", "flow:y"), one = read("cells.vtu", "cell:flow:1");
  const TetMesh mag = read("cells.vtu", "flow");
  ASSERT_TRUE(y.cellData());
  EXPECT_EQ(y.cellScalars(), one.cellScalars());
  EXPECT_EQ(mag.scalarName(), "flow:mag");
  for (size_t t = 0; t < y.tetCount(); ++t) {
    const double c = double(t / 6);
    ASSERT_NEAR(y.cellScalars()[t], -0.5 + 0.01 * c, 1e-15);
    const double m =
        std::sqrt(std::cos(0.3 * c) * std::cos(0.3 * c) + (-0.5 + 0.01 * c) * (-0.5 + 0.01 * c) +
                  std::sin(0.2 * c) * std::sin(0.2 * c));
    ASSERT_NEAR(mag.cellScalars()[t], m, 1e-15);
  }
  EXPECT_THROW(read("cells.vtu", "flow:3"), std::runtime_error);
  EXPECT_THROW(read("cells.vtu", "flow:w"), std::runtime_error);
  EXPECT_THROW(read("cells.vtu", "point:heat"), std::runtime_error);
}

TEST_F(VtkCellFiles, AMissingArrayNamesTheArraysThereAre) {
  try {
    read("cells.vtu", "pressure");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cells.vtu: no array 'pressure'"), std::string::npos) << what;
    EXPECT_NE(what.find("point arrays: none"), std::string::npos) << what;
    EXPECT_NE(what.find("cell arrays: "), std::string::npos) << what;
    EXPECT_NE(what.find("'heat'"), std::string::npos) << what;
    EXPECT_NE(what.find("'flow'"), std::string::npos) << what;
  }
}

TEST(CellData, PointArrayWinsOverACellArrayOfTheSameName) {
  const fs::path dir = testing::scratchDir("tet_cell_both");
  const fs::path file = writeText(
      dir, "both.vtk",
      "# vtk DataFile Version 3.0\nboth\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 double\n"
      "0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n"
      "POINT_DATA 4\nSCALARS t double 1\nLOOKUP_TABLE default\n1 2 3 4\n"
      "CELL_DATA 1\nSCALARS t double 1\nLOOKUP_TABLE default\n7\n");
  MeshReadOptions options;
  options.field = "t";
  const TetMesh point = readMesh(file.string(), options);
  EXPECT_FALSE(point.cellData());
  EXPECT_EQ(point.scalars(), (std::vector<double>{1, 2, 3, 4}));
  options.field = "cell:t";
  const TetMesh cell = readMesh(file.string(), options);
  ASSERT_TRUE(cell.cellData());
  EXPECT_EQ(cell.cellScalars(), (std::vector<double>{7}));
  options.field = "point:t";
  EXPECT_FALSE(readMesh(file.string(), options).cellData());
  options.field = "";  // the first point array
  EXPECT_FALSE(readMesh(file.string(), options).cellData());
  options.cellToPoint = true;  // then cell arrays first: 7 at every vertex
  const TetMesh converted = readMesh(file.string(), options);
  EXPECT_EQ(converted.scalars(), (std::vector<double>{7, 7, 7, 7}));
}

// Gmsh $ElementData: the 3-D elements' values become the cell array (a hexahedron's six
// tets share its value); a triangle's value is read and dropped; unlisted cells hold 0.
TEST(CellData, GmshElementDataIsACellArray) {
  const fs::path dir = testing::scratchDir("tet_cell_gmsh");
  const fs::path file = writeText(
      dir, "cells.msh",
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n9\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n"
      "5 0 0 1\n6 1 0 1\n7 1 1 1\n8 0 1 1\n9 0 0 2\n$EndNodes\n$Elements\n4\n"
      "10 2 2 1 1 1 2 3\n20 5 2 1 1 1 2 3 4 5 6 7 8\n30 4 2 1 1 5 6 8 9\n"
      "40 4 2 1 1 6 7 8 9\n$EndElements\n"
      "$ElementData\n1\n\"density\"\n1\n0.0\n3\n0\n1\n3\n10 99.0\n20 2.5\n30 -1.0\n"
      "$EndElementData\n");
  const TetMesh mesh = readMesh(file.string(), {});
  ASSERT_TRUE(mesh.cellData());
  EXPECT_EQ(mesh.scalarName(), "density");
  ASSERT_EQ(mesh.tetCount(), 8u);
  EXPECT_EQ(mesh.cellScalars(), (std::vector<double>{2.5, 2.5, 2.5, 2.5, 2.5, 2.5, -1.0, 0.0}));
  MeshReadOptions convert;
  convert.cellToPoint = true;
  const TetMesh points = readMesh(file.string(), convert);
  // Node 5 (index 4) is used by the hexahedron and the first tet: (2.5 − 1)/2; node 9
  // (index 8) by both tets: (−1 + 0)/2; node 1 only by the hexahedron.
  EXPECT_DOUBLE_EQ(points.scalars()[4], 0.75);
  EXPECT_DOUBLE_EQ(points.scalars()[8], -0.5);
  EXPECT_DOUBLE_EQ(points.scalars()[0], 2.5);
}

// A file with no point or cell array keeps the documented zero field (with a note).
TEST(CellData, GeometryOnlyFileGetsTheZeroField) {
  const fs::path dir = testing::scratchDir("tet_cell_none");
  const fs::path file = writeText(
      dir, "bare.vtk",
      "# vtk DataFile Version 3.0\nbare\nASCII\nDATASET UNSTRUCTURED_GRID\n"
      "POINTS 4 double\n0 0 0 1 0 0 0 1 0 0 0 1\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n");
  const TetMesh mesh = readMesh(file.string(), {});
  EXPECT_FALSE(mesh.cellData());
  EXPECT_EQ(mesh.scalarName(), "zero");
  MeshReadOptions options;
  options.field = "t";
  EXPECT_THROW(readMesh(file.string(), options), std::runtime_error);
  // Rendered with the default transfer function it would be blank: refused in one line
  // naming the file; with a transfer function of the user's it renders its shape.
  SceneSpec spec;
  spec.width = spec.height = 16;
  try {
    (void)resolveSceneFor(mesh, file.string(), spec);
    FAIL() << "a geometry-only file was accepted without a transfer function";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    EXPECT_NE(what.find("geometry only"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  spec.tf = TransferFunction({{0.0, {1.0, 1.0, 1.0}}}, {{0.0, 1.0}});
  const Scene scene = resolveSceneFor(mesh, file.string(), spec);
  EXPECT_EQ(scene.tf.opacity(0.0), 1.0);
}

}  // namespace
}  // namespace tet
