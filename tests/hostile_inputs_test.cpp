// SPDX-License-Identifier: AGPL-3.0-or-later
// Degenerate tets inside valid meshes, hostile placements and hostile values (issue 9,
// items 5 and 6), over every backend. References: the image of the same region without
// the degenerate tets, the same scene untransformed, and closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "io/surface_files.h"
#include "mesh/grid.h"
#include "mesh/tetgen_mesher.h"
#include "render/integrator.h"
#include "render/renderer.h"
#include "render/segment_source.h"
#include "tetrender/compare.h"
#include "test_paths.h"

namespace tet {
namespace {

double linearField(const glm::dvec3& p) { return p.x + 2.0 * p.y + 3.0 * p.z; }

TetMesh withLinearField(const std::vector<glm::dvec3>& points, std::vector<Tet> tets) {
  std::vector<double> s;
  for (const auto& p : points) s.push_back(linearField(p));
  return TetMesh(points, std::move(tets), std::move(s));
}

CameraSpec obliqueView(const Bounds& box, int size) {
  CameraSpec spec;
  const glm::dvec3 mid = 0.5 * (box.lo + box.hi);
  spec.target = mid;
  spec.eye = mid + glm::dvec3(1.7, -1.1, 1.3) * box.diagonal();
  spec.up = {0, 0, 1};
  spec.fovDeg = 35.0;
  spec.width = spec.height = size;
  return spec;
}

// Orthographic along +z with binary-exact origins on the grid's lines (see the watertight
// test): rays run exactly along edges and inside walls.
CameraSpec latticeView() {
  CameraSpec spec;
  spec.eye = {1.875, 1.875, -5.0};
  spec.target = {1.875, 1.875, 0.0};
  spec.up = {0, 1, 0};
  spec.orthographic = true;
  spec.heightWorld = 8.0;
  spec.width = spec.height = 32;
  return spec;
}

class HostileInputs : public ::testing::TestWithParam<BackendKind> {
 protected:
  // Renders with the exact integrator and no early termination.
  std::optional<Image> image(const TetMesh& mesh, const CameraSpec& spec,
                             const TransferFunction& tf, double unit, bool cull = true) {
    const Camera camera(spec);
    const std::unique_ptr<SegmentSource> source =
        makeSegmentSource(GetParam(), mesh, camera, tf, SourceOptions{cull, {}});
    const Integrator integ =
        makeIntegrator(IntegratorSettings{IntegratorKind::kExact, 8, unit, 128}, tf);
    RenderSettings settings;
    settings.termination = 0.0;
    return render(camera, *source, integ, settings);
  }

  static double maxDifference(const Image& a, const Image& b) {
    double m = 0.0;
    for (size_t i = 0; i < a.rgba.size(); ++i) {
      if (std::isnan(a.rgba[i]) || std::isnan(b.rgba[i])) return INFINITY;
      m = std::max(m, double(std::abs(a.rgba[i] - b.rgba[i])));
    }
    return m;
  }
  static bool hasNaN(const Image& a) {
    for (float v : a.rgba)
      if (!std::isfinite(v)) return true;
    return false;
  }

  TransferFunction m_ramp = TransferFunction::ramp(0.0, 24.0);
};

#define TET_IMAGE_OR_FAIL(var, expr) \
  auto var = (expr);                 \
  if (!var) GTEST_FAIL() << backendName(GetParam()) << ": not in this build (every backend is)";

// paper5 cells disagree on the diagonals of the walls they share; a flat tet of the wall's
// four (coplanar) vertices closes each such wall, which makes the mesh conforming. Flat tets
// occupy no space and yield no crossing: the image is bit for bit the same (tolerance 0).
TEST_P(HostileInputs, CoplanarFlatTetsClosingPaper5WallsChangeNothing) {
  const GridDims d{5, 5, 5};
  const auto points = regularGridPoints(d, {0, 0, 0}, {1, 1, 1});
  auto tets = splitGrid(d, GridSplit::kPaper5);
  const TetMesh plain = withLinearField(points, tets);
  for (uint32_t k = 0; k < 4; ++k)
    for (uint32_t j = 0; j < 4; ++j)
      for (uint32_t i = 1; i < 4; ++i)  // the walls x = i, between cells i−1 and i
        tets.push_back({d.index(i, j, k), d.index(i, j + 1, k), d.index(i, j, k + 1),
                        d.index(i, j + 1, k + 1)});
  const TetMesh closed = withLinearField(points, tets);
  ASSERT_EQ(closed.zeroVolumeCount(), 48u);
  for (bool cull : {true, false}) {
    for (const CameraSpec& spec : {obliqueView(plain.bounds(), 48), latticeView()}) {
      TET_IMAGE_OR_FAIL(a, image(plain, spec, m_ramp, 2.0, cull));
      TET_IMAGE_OR_FAIL(b, image(closed, spec, m_ramp, 2.0, cull));
      EXPECT_FALSE(hasNaN(*b));
      EXPECT_EQ(maxDifference(*a, *b), 0.0) << "cull " << cull;
    }
  }
}

// A kuhn6 grid with, inserted: an edge split at its midpoint (all tets around it halved)
// plus a collinear tet on it, a tet with a duplicate (coincident) vertex, a tet with a
// repeated index, a cap (a vertex 1e-12 above a face, the tet split into four: one of them
// flat to 1e-12, dihedral angles near 180°) and needles (a vertex 1e-12 from another).
// The field is linear, so every refinement represents the same field: the image equals
// the plain grid's up to rounding in the split crossings and float storage (1e-6).
TEST_P(HostileInputs, DegenerateTetsInsideAKuhn6GridRenderAsTheGrid) {
  const GridDims d{5, 5, 5};
  auto points = regularGridPoints(d, {0, 0, 0}, {1, 1, 1});
  const auto base = splitGrid(d, GridSplit::kKuhn6);
  const TetMesh plain = withLinearField(points, base);
  std::vector<Tet> tets;
  // Split every tet around the interior z edge (2,2,1)–(2,2,2) at its midpoint.
  const uint32_t a = d.index(2, 2, 1), b = d.index(2, 2, 2);
  const uint32_t m = uint32_t(points.size());
  points.push_back({2, 2, 1.5});
  for (const Tet& t : base) {
    const bool hasA = std::find(t.begin(), t.end(), a) != t.end();
    const bool hasB = std::find(t.begin(), t.end(), b) != t.end();
    if (!(hasA && hasB)) {
      tets.push_back(t);
      continue;
    }
    Tet t1 = t, t2 = t;
    std::replace(t1.begin(), t1.end(), b, m);
    std::replace(t2.begin(), t2.end(), a, m);
    tets.push_back(t1);
    tets.push_back(t2);
  }
  const uint32_t far = d.index(3, 3, 3);
  tets.push_back({a, m, b, far});  // collinear: a, m, b on one line
  const uint32_t dup = uint32_t(points.size());
  points.push_back(points[far]);
  tets.push_back({far, dup, d.index(3, 3, 2), d.index(3, 2, 3)});  // coincident vertices
  tets.push_back({far, far, d.index(3, 3, 2), d.index(3, 2, 3)});  // repeated index
  // A cap and needles in the first tet of cell (0,0,0): q just above its face 0.
  const Tet t0 = tets.front();
  tets.erase(tets.begin());
  const glm::dvec3 c = (points[t0[1]] + points[t0[2]] + points[t0[3]]) / 3.0;
  const glm::dvec3 toApex = points[t0[0]] - c;
  const uint32_t q = uint32_t(points.size());
  points.push_back(c + 1e-12 * toApex);
  tets.push_back({q, t0[1], t0[2], t0[3]});  // the cap
  tets.push_back({t0[0], q, t0[2], t0[3]});
  tets.push_back({t0[0], t0[1], q, t0[3]});
  tets.push_back({t0[0], t0[1], t0[2], q});
  const TetMesh hostile = withLinearField(points, tets);
  ASSERT_GE(hostile.zeroVolumeCount(), 3u);
  for (bool cull : {true, false}) {
    for (const CameraSpec& spec : {obliqueView(plain.bounds(), 48), latticeView()}) {
      TET_IMAGE_OR_FAIL(x, image(plain, spec, m_ramp, 2.0, cull));
      TET_IMAGE_OR_FAIL(y, image(hostile, spec, m_ramp, 2.0, cull));
      EXPECT_FALSE(hasNaN(*y));
      EXPECT_LE(maxDifference(*x, *y), 1e-6) << "cull " << cull;
    }
  }
}

// A sliver (dihedral angles ~1e-9 rad = 6e-8°) between two pyramids that disagree on the
// diagonal of their common base: with the base flat (δ = 0) the flat tet has no volume and
// the double pyramid is the same region. Chords differ by at most ~δ, so images by ~1e-9.
TEST_P(HostileInputs, SliverBetweenTwoPyramidsRendersAsTheFlatCase) {
  auto mesh = [](double delta) {
    std::vector<glm::dvec3> p{{0, 0, 0},     {1, 0, 0},     {1, 1, 0},
                              {0, 1, delta}, {0.5, 0.5, 1}, {0.5, 0.5, -1}};
    return withLinearField(p,
                           {{0, 1, 2, 4}, {0, 2, 3, 4}, {0, 1, 3, 5}, {1, 2, 3, 5}, {0, 1, 2, 3}});
  };
  const TetMesh sliver = mesh(1e-9), flat = mesh(0.0);
  ASSERT_EQ(sliver.zeroVolumeCount(), 0u);
  ASSERT_EQ(flat.zeroVolumeCount(), 1u);
  CameraSpec side = obliqueView(flat.bounds(), 48);
  CameraSpec top;  // straight down onto the base: every ray crosses the sliver
  top.eye = {0.5, 0.5, 5};
  top.target = {0.5, 0.5, 0};
  top.up = {0, 1, 0};
  top.orthographic = true;
  top.heightWorld = 1.5;
  top.width = top.height = 48;
  for (const CameraSpec& spec : {side, top}) {
    TET_IMAGE_OR_FAIL(a, image(flat, spec, m_ramp, 0.5));
    TET_IMAGE_OR_FAIL(b, image(sliver, spec, m_ramp, 0.5));
    EXPECT_FALSE(hasNaN(*b));
    EXPECT_LE(maxDifference(*a, *b), 1e-6);
  }
}

// ---- hostile placements ------------------------------------------------------------------

// The same scene moved by 1e6 and 1e9 and scaled by 1e-6 and 1e6 (camera and unit distance
// alike) gives the same image within 1e-4 8-bit levels. Moved coordinates are rounded (to
// 1.2e-7 at 1e9): the reference is the scene those rounded coordinates describe, moved back
// exactly (Sterbenz), so that only the renderer's arithmetic is compared, not the input's.
TEST_P(HostileInputs, TranslatedAndScaledScenesGiveTheSameImage) {
  TetGenOptions options;
  const TetMesh sphere =
      tetrahedralizeSurface(readSurface(std::string(TET_MESHES_DIR) + "/sphere.off"), options,
                            "sphere.off")
          .mesh;
  const TransferFunction tf = TransferFunction::ramp(-2.0, 2.0);
  std::vector<double> s;
  for (const auto& v : sphere.positions()) s.push_back(linearField(v));
  const CameraSpec spec0 = obliqueView(sphere.bounds(), 40);
  struct Placement {
    double scale;
    glm::dvec3 shift;
  };
  for (const Placement& pl :
       {Placement{1.0, glm::dvec3(1e6, -1e6, 1e6)}, Placement{1.0, glm::dvec3(1e9, 1e9, -1e9)},
        Placement{1e-6, glm::dvec3(0.0)}, Placement{1e6, glm::dvec3(0.0)}}) {
    auto there = [&](const glm::dvec3& v) { return v * pl.scale + pl.shift; };
    auto back = [&](const glm::dvec3& v) { return (v - pl.shift) / pl.scale; };
    std::vector<glm::dvec3> moved, returned;
    for (const auto& v : sphere.positions()) {
      moved.push_back(there(v));
      returned.push_back(back(moved.back()));
    }
    CameraSpec spec = spec0, specBack = spec0;
    spec.eye = there(spec0.eye);
    spec.target = there(spec0.target);
    specBack.eye = back(spec.eye);
    specBack.target = back(spec.target);
    TET_IMAGE_OR_FAIL(ref, image(TetMesh(returned, sphere.tets(), s), specBack, tf, 0.5));
    TET_IMAGE_OR_FAIL(img, image(TetMesh(moved, sphere.tets(), s), spec, tf, 0.5 * pl.scale));
    EXPECT_FALSE(hasNaN(*img));
    EXPECT_LE(maxDifference(*ref, *img), 1e-4 / 255.0)
        << "scale " << pl.scale << ", shift " << pl.shift.x;
  }
}

// ---- hostile values ----------------------------------------------------------------------

class HostileValues : public HostileInputs {
 protected:
  void SetUp() override {
    m_points = regularGridPoints(m_dims, {0, 0, 0}, {1, 1, 1});
    m_tets = splitGrid(m_dims, GridSplit::kAlt5);
  }
  TetMesh gridWith(const std::vector<double>& s) const { return TetMesh(m_points, m_tets, s); }
  std::vector<double> field(double (*f)(const glm::dvec3&)) const {
    std::vector<double> s;
    for (const auto& p : m_points) s.push_back(f(p));
    return s;
  }
  // Along +z, origins at x, y = k/4 − 2: chord 4 through the box [0,4]³ where inside.
  CameraSpec ortho() const { return latticeView(); }

  GridDims m_dims{5, 5, 5};
  std::vector<glm::dvec3> m_points;
  std::vector<Tet> m_tets;
};

// NaN and ±Inf scalars: the documented rule is that a tet with a non-finite vertex scalar
// is fully transparent. The image equals that of the mesh without those tets.
TEST_P(HostileValues, NonFiniteScalarsMakeTheirTetsTransparent) {
  auto s = field(linearField);
  s[m_dims.index(1, 1, 1)] = std::numeric_limits<double>::quiet_NaN();
  s[m_dims.index(3, 2, 2)] = std::numeric_limits<double>::infinity();
  s[m_dims.index(2, 3, 1)] = -std::numeric_limits<double>::infinity();
  const TetMesh hostile = gridWith(s);
  std::vector<Tet> kept;
  for (const Tet& t : m_tets)
    if (std::isfinite(s[t[0]] + s[t[1]] + s[t[2]] + s[t[3]])) kept.push_back(t);
  ASSERT_LT(kept.size(), m_tets.size());
  const TetMesh without(m_points, kept, s);
  for (bool cull : {true, false}) {
    for (const CameraSpec& spec : {obliqueView(hostile.bounds(), 40), ortho()}) {
      TET_IMAGE_OR_FAIL(a, image(hostile, spec, m_ramp, 2.0, cull));
      TET_IMAGE_OR_FAIL(b, image(without, spec, m_ramp, 2.0, cull));
      EXPECT_FALSE(hasNaN(*a));
      EXPECT_EQ(maxDifference(*a, *b), 0.0) << "cull " << cull;
    }
  }
}

// One knot: colour and opacity constant everywhere. Along +z every ray inside crosses 4
// units: A = 1 − exp(−α·4/u) exactly, C = rgb·A.
TEST_P(HostileValues, OneKnotTransferFunctionIsConstant) {
  const TransferFunction one({{7.0, {0.25, 0.5, 1.0}}}, {{7.0, 0.75}});
  TET_IMAGE_OR_FAIL(img, image(gridWith(field(linearField)), ortho(), one, 2.0));
  const Camera camera(ortho());
  for (int y = 0; y < 32; ++y) {
    for (int x = 0; x < 32; ++x) {
      const Ray r = camera.pixelRay(x, y);
      const bool inside = r.origin.x > 0 && r.origin.x < 4 && r.origin.y > 0 && r.origin.y < 4;
      if (!inside) continue;
      const double a = -std::expm1(-0.75 * 4.0 / 2.0);
      EXPECT_NEAR(img->pixel(x, y)[3], a, 1e-7);
      EXPECT_NEAR(img->pixel(x, y)[2], a, 1e-7);
      EXPECT_NEAR(img->pixel(x, y)[0], 0.25 * a, 1e-7);
    }
  }
}

// An opacity step (coincident knots) at s = 2 with the field s = x: along +z a ray at x
// sees opacity 0 for x < 2 and 1 for x >= 2 (the value above the step holds at the knot);
// three coincident knots behave as two. A constant field exactly on the step takes the
// value above it.
TEST_P(HostileValues, OpacityStepAndCoincidentKnotsFollowTheDocumentedRule) {
  const TransferFunction step({{0.0, {1, 1, 1}}}, {{2.0, 0.0}, {2.0, 1.0}});
  const TransferFunction triple({{0.0, {1, 1, 1}}}, {{2.0, 0.0}, {2.0, 0.5}, {2.0, 1.0}});
  const TetMesh mesh = gridWith(field([](const glm::dvec3& p) { return p.x; }));
  const TetMesh onKnot = gridWith(std::vector<double>(m_points.size(), 2.0));
  const Camera camera(ortho());
  for (const TransferFunction* tf : {&step, &triple}) {
    TET_IMAGE_OR_FAIL(img, image(mesh, ortho(), *tf, 2.0));
    TET_IMAGE_OR_FAIL(flat, image(onKnot, ortho(), *tf, 2.0));
    for (int y = 0; y < 32; ++y) {
      for (int x = 0; x < 32; ++x) {
        const Ray r = camera.pixelRay(x, y);
        if (!(r.origin.x > 0 && r.origin.x < 4 && r.origin.y > 0 && r.origin.y < 4)) continue;
        const double full = -std::expm1(-1.0 * 4.0 / 2.0);
        EXPECT_NEAR(img->pixel(x, y)[3], r.origin.x >= 2.0 ? full : 0.0, 1e-7)
            << "x = " << r.origin.x;
        EXPECT_NEAR(flat->pixel(x, y)[3], full, 1e-7);
      }
    }
  }
}

// Zero opacity everywhere: nothing is visible, every pixel is exactly 0.
TEST_P(HostileValues, ZeroOpacityEverywhereGivesAnEmptyImage) {
  const TransferFunction none({{0.0, {1, 1, 1}}, {24.0, {1, 0, 0}}}, {{0.0, 0.0}, {24.0, 0.0}});
  for (bool cull : {true, false}) {
    TET_IMAGE_OR_FAIL(img, image(gridWith(field(linearField)), ortho(), none, 2.0, cull));
    for (float v : img->rgba) EXPECT_EQ(v, 0.0f);
  }
}

// Scalars and knots near 1e300 (and near 1e-300): the transfer function is scale-free, so
// the image equals that of the unscaled field with unscaled knots.
TEST_P(HostileValues, ScalarRangesNear1e300GiveTheUnscaledImage) {
  const auto s = field(linearField);
  TET_IMAGE_OR_FAIL(ref, image(gridWith(s), obliqueView(gridWith(s).bounds(), 40), m_ramp, 2.0));
  for (double k : {1e300, 1e-300}) {
    std::vector<double> scaled;
    for (double v : s) scaled.push_back(v * k);
    const TransferFunction tf = TransferFunction::ramp(0.0, 24.0 * k);
    TET_IMAGE_OR_FAIL(img, image(gridWith(scaled), obliqueView(gridWith(s).bounds(), 40), tf, 2.0));
    EXPECT_FALSE(hasNaN(*img)) << "scale " << k;
    EXPECT_LE(maxDifference(*ref, *img), 1e-6) << "scale " << k;
  }
}

// Non-finite knots are a clear error, never a NaN pixel later.
TEST(HostileTransferFunctions, NonFiniteKnotsAreRejected) {
  EXPECT_THROW(TransferFunction::ramp(0.0, INFINITY), std::invalid_argument);
  EXPECT_THROW(TransferFunction::ramp(NAN, 1.0), std::invalid_argument);
  EXPECT_THROW(TransferFunction({{0.0, {1, 1, 1}}}, {{0.0, NAN}}), std::invalid_argument);
}

// The hard TetGen inputs: meshed (with and without quality refinement), rendered by every
// backend there is, crossing sets compared tet by tet (disagreements settled exactly) and
// against the exhaustive exact reference; no NaN pixel.
TEST(HardTetGenInputs, SlitSpikeAndWedgeAgreeAcrossBackends) {
  for (const char* file : {"slit-1.smesh", "spike-1-10.smesh", "wedge-1.smesh"}) {
    for (double quality : {0.0, 2.0}) {
      TetGenOptions options;
      options.quality = quality;
      const TetMesh m = tetrahedralizeSurface(readSurface(std::string(TET_MESHES_DIR) + "/" + file),
                                              options, file)
                            .mesh;
      std::vector<double> s;
      for (const auto& p : m.positions()) s.push_back(linearField(p));
      const TetMesh mesh(m.positions(), m.tets(), s);
      const TransferFunction tf = TransferFunction::ramp(mesh.scalarMin(), mesh.scalarMax());
      const Camera camera(obliqueView(mesh.bounds(), 64));
      std::vector<std::unique_ptr<SegmentSource>> owned;
      std::vector<const SegmentSource*> sources;
      for (BackendKind kind : kAllBackends) {
        owned.push_back(makeSegmentSource(kind, mesh, camera, tf));
        sources.push_back(owned.back().get());
      }
      const SegmentComparison cmp = compareSegments(mesh, camera, sources, 5);
      EXPECT_TRUE(cmp.agrees()) << file << " q" << quality << ": " << cmp.summary();
      SourceStats stats;
      const auto tets = contributingTets(mesh, tf, true, stats);
      const ReferenceCheck ref = referenceCheck(mesh, camera, tets, sources, 4);
      EXPECT_TRUE(ref.agrees()) << file << " q" << quality;
      const Integrator integ = makeIntegrator(IntegratorSettings{}, tf);
      for (const SegmentSource* src : sources) {
        const Image img = render(camera, *src, integ, RenderSettings{});
        for (float v : img.rgba) ASSERT_TRUE(std::isfinite(v)) << file << " " << src->name();
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, HostileInputs, ::testing::ValuesIn(kAllBackends),
                         [](const auto& info) { return std::string(backendName(info.param)); });
INSTANTIATE_TEST_SUITE_P(Backends, HostileValues, ::testing::ValuesIn(kAllBackends),
                         [](const auto& info) { return std::string(backendName(info.param)); });

}  // namespace
}  // namespace tet
