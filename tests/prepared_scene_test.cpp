// SPDX-License-Identifier: AGPL-3.0-or-later
// The prepared scene's three lifetimes (tetrender/prepared_scene.h): a view of a kept look
// renders exactly what a scene prepared from nothing renders, for every backend, and
// builds only its per-view part; the per-mesh part is built once and refuses a mesh the
// walk cannot take with the same reason every time.
#include "tetrender/prepared_scene.h"

#include <gtest/gtest.h>

#include "mesh/grid.h"
#include "render/renderer.h"
#include "tetrender/scene.h"

namespace tet {
namespace {

TetMesh gridMesh() {
  const GridDims d{7, 6, 5};
  auto points = regularGridPoints(d, {0, 0, 0}, {1, 1, 1});
  std::vector<double> scalars(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    scalars[i] = 0.1 * points[i].x + 0.05 * points[i].z * points[i].y;
  return gridToTetMesh(d, std::move(points), std::move(scalars), GridSplit::kAlt5);
}

Scene sceneOf(const TetMesh& mesh, BackendKind backend) {
  SceneSpec spec;
  spec.width = 40;
  spec.height = 32;
  spec.backend = backend;
  return resolveSceneFor(mesh, "grid", spec);
}

Image renderOf(const PreparedScene& p) {
  RenderSettings settings;
  settings.termination = 0.0;
  return render(p.camera, *p.source, p.integrator(), settings);
}

CameraSpec moved(CameraSpec c) {
  c.eye += glm::dvec3(1.5, -2.0, 0.5);
  return c;
}

TEST(PreparedScene, AViewOfAKeptLookRendersWhatAFreshSceneRenders) {
  const TetMesh mesh = gridMesh();
  for (const BackendKind backend : kAllBackends) {
    const Scene scene = sceneOf(mesh, backend);
    const PreparedScene first = prepare(scene, mesh);
    const PreparedScene second = prepareView(first.look, moved(scene.camera));
    Scene fromNothing = scene;
    fromNothing.camera = moved(scene.camera);
    const PreparedScene fresh = prepare(fromNothing, mesh);
    const Image a = renderOf(second), b = renderOf(fresh);
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    EXPECT_EQ(a.rgba, b.rgba) << backendName(backend);
    EXPECT_EQ(second.look.get(), first.look.get()) << "the look is shared";
    double alpha = 0.0;
    for (size_t i = 3; i < a.rgba.size(); i += 4) alpha += a.rgba[i];
    EXPECT_GT(alpha, 1.0) << backendName(backend) << ": the view shows the mesh";
  }
}

TEST(PreparedScene, TheSourceKeepsItsLookAlive) {
  // A backend refers to its look's transfer function: holding the source must be enough.
  const TetMesh mesh = gridMesh();
  for (const BackendKind backend : kAllBackends) {
    const Scene scene = sceneOf(mesh, backend);
    std::shared_ptr<const SegmentSource> source;
    std::weak_ptr<const PreparedLook> look;
    Image before;
    {
      const PreparedScene p = prepare(scene, mesh);
      before = renderOf(p);
      source = p.source;
      look = p.look;
    }
    ASSERT_FALSE(look.expired()) << backendName(backend);
    const auto held = look.lock();
    RenderSettings settings;
    settings.termination = 0.0;
    EXPECT_EQ(render(Camera(scene.camera), *source, held->integrator(), settings).rgba, before.rgba);
    source.reset();
  }
}

TEST(PreparedScene, TheWalksPerMeshPartIsBuiltOnceAndSharedByEveryLook) {
  const TetMesh mesh = gridMesh();
  const Scene scene = sceneOf(mesh, BackendKind::kWalk);
  auto meshPart = std::make_shared<const PreparedMesh>(mesh, "grid");
  const auto walk = meshPart->sourceOptions(BackendKind::kWalk).walkMesh;
  ASSERT_TRUE(walk);
  EXPECT_EQ(meshPart->sourceOptions(BackendKind::kWalk).walkMesh, walk);
  EXPECT_FALSE(meshPart->sourceOptions(BackendKind::kProjection).walkMesh);
  // Two transfer functions over the one mesh part: each its own look, one walk mesh.
  const PreparedScene a =
      prepare(meshPart, BackendKind::kWalk, scene.tf, scene.integrator, scene.camera);
  const TransferFunction other({{0.0, {1, 1, 1}}, {1.0, {1, 0, 0}}}, {{0.0, 0.2}, {1.0, 0.9}});
  const PreparedScene b =
      prepare(meshPart, BackendKind::kWalk, other, scene.integrator, scene.camera);
  EXPECT_NE(a.look.get(), b.look.get());
  EXPECT_EQ(&a.look->mesh(), &b.look->mesh());
  EXPECT_TRUE(a.look->same(BackendKind::kWalk, scene.tf, scene.integrator));
  EXPECT_FALSE(a.look->same(BackendKind::kWalk, other, scene.integrator));
  EXPECT_FALSE(a.look->same(BackendKind::kBvh, scene.tf, scene.integrator));
  IntegratorSettings samples = scene.integrator;
  samples.kind = IntegratorKind::kSamples;
  EXPECT_FALSE(a.look->same(BackendKind::kWalk, scene.tf, samples));
  EXPECT_NE(renderOf(a).rgba, renderOf(b).rgba);
}

TEST(PreparedScene, ATransferFunctionEditRendersWhatAFreshPrepareOfTheNewOneRenders) {
  // The viewer's edit: a new look over the kept mesh part (the walk's face pairing and
  // shape pass are not rebuilt) against a scene prepared from nothing with the new
  // transfer function; edits that hide part of the mesh, show all of it, and hide more.
  const TetMesh mesh = gridMesh();
  const std::vector<TransferFunction> edits{
      TransferFunction({{0.0, {1, 1, 1}}, {1.0, {1, 0, 0}}}, {{0.3, 0.0}, {0.6, 0.8}}),
      TransferFunction({{0.0, {0, 1, 1}}, {1.0, {1, 0, 1}}}, {{0.0, 0.2}, {1.0, 0.9}}),
      TransferFunction({{0.0, {1, 1, 0}}}, {{0.5, 0.0}, {0.5, 0.7}, {0.55, 0.0}})};
  for (const BackendKind backend : kAllBackends) {
    const Scene scene = sceneOf(mesh, backend);
    auto meshPart = std::make_shared<const PreparedMesh>(mesh, "grid");
    const PreparedScene first =
        prepare(meshPart, backend, scene.tf, scene.integrator, scene.camera);
    const auto walk = meshPart->sourceOptions(BackendKind::kWalk).walkMesh;
    for (const TransferFunction& tf : edits) {
      const PreparedScene edited = prepare(meshPart, backend, tf, scene.integrator, scene.camera);
      Scene fromNothing = scene;
      fromNothing.tf = tf;
      const PreparedScene fresh = prepare(fromNothing, mesh);
      const Image a = renderOf(edited), b = renderOf(fresh);
      EXPECT_EQ(a.rgba, b.rgba) << backendName(backend);
      EXPECT_NE(a.rgba, renderOf(first).rgba) << backendName(backend) << ": the edit shows";
      EXPECT_EQ(edited.source->stats().tetsKept, fresh.source->stats().tetsKept);
      EXPECT_EQ(&edited.look->mesh(), meshPart.get());
      EXPECT_EQ(meshPart->sourceOptions(BackendKind::kWalk).walkMesh, walk)
          << "the walk's per-mesh part is kept";
    }
  }
}

TEST(PreparedScene, AMeshTheWalkRefusesIsRefusedWithTheSameReasonEveryTime) {
  // Three tets on one face: the walk cannot order their crossings (WalkSource's test).
  std::vector<glm::dvec3> points{{0, 0, 0},     {1, 0, 0},      {0, 1, 0},
                                 {0.3, 0.3, 1}, {0.3, 0.3, -1}, {0.2, 0.2, 0.8}};
  std::vector<Tet> tets{{0, 1, 2, 3}, {0, 1, 2, 4}, {0, 1, 2, 5}};
  const TetMesh mesh(points, tets, std::vector<double>(points.size(), 0.5));
  const PreparedMesh part(mesh, "three");
  std::string first;
  for (int i = 0; i < 2; ++i) {
    try {
      part.sourceOptions(BackendKind::kWalk);
      FAIL() << "the walk took a face held by three tets";
    } catch (const std::invalid_argument& e) {
      if (i == 0) first = e.what();
      EXPECT_EQ(std::string(e.what()), first);
      EXPECT_NE(first.find("held by more than two tets"), std::string::npos) << first;
    }
  }
  EXPECT_NO_THROW(part.sourceOptions(BackendKind::kBvh));
}

}  // namespace
}  // namespace tet
