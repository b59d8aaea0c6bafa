// SPDX-License-Identifier: AGPL-3.0-or-later
// Renders a unit cube of constant scalar through the installed package and checks the
// centre pixel against the emission–absorption model in closed form: with constant
// opacity α, colour c and unit distance u, a ray crossing length L gives
// A = 1 − exp(−αL/u) and C = c·A (docs/conventions.md §5). Exits 0 when it holds.
#include <cmath>
#include <cstdio>
#include <exception>

#include "io/image_io.h"
#include "mesh/grid.h"
#include "render/camera.h"
#include "render/renderer.h"
#include "render/transfer_function.h"
#include "tetrender/check.h"
#include "tetrender/render.h"
#include "tetrender/scene.h"

int main() {
  try {
    const tet::GridDims dims{3, 3, 3};
    auto points = tet::regularGridPoints(dims, glm::dvec3(0.0), glm::dvec3(0.5));
    std::vector<double> scalars(points.size(), 0.5);
    const tet::TetMesh mesh =
        tet::gridToTetMesh(dims, std::move(points), std::move(scalars), tet::GridSplit::kAlt5);

    const double alpha = 0.6, unitDistance = 0.5;
    const glm::dvec3 rgb(0.2, 0.4, 0.8);
    const tet::TransferFunction tf({{0.0, rgb}, {1.0, rgb}}, {{0.0, alpha}, {1.0, alpha}});
    tet::CameraSpec spec;
    spec.eye = {0.5, 0.5, 5.0};
    spec.target = {0.5, 0.5, 0.5};
    spec.orthographic = true;
    spec.heightWorld = 2.0;
    spec.width = spec.height = 16;
    const tet::Camera camera(spec);
    const auto source = tet::makeSegmentSource(tet::BackendKind::kWalk, mesh, camera, tf);
    const tet::Integrator integrator = tet::makeIntegrator(
        {.kind = tet::IntegratorKind::kExact, .unitDistance = unitDistance}, tf);
    const tet::Image image = tet::render(camera, *source, integrator, tet::RenderSettings{});

    // Pixel (6, 7): its ray runs through the inside of the cube, clear of the grid and
    // diagonal planes (centre at 0.3125, 0.5625 in x, y).
    const float* p = image.pixel(6, 7);
    const double expected = 1.0 - std::exp(-alpha * 1.0 / unitDistance);
    bool ok = std::abs(p[3] - expected) < 1e-5;
    for (int c = 0; c < 3; ++c) ok = ok && std::abs(p[c] - rgb[c] * expected) < 1e-5;
    // A corner pixel sees no tet at all.
    ok = ok && image.pixel(0, 0)[3] == 0.0f;
    std::printf("consumer: %zu tets, A = %.7f (expected %.7f), C = %.7f %.7f %.7f: %s\n",
                mesh.tetCount(), p[3], expected, p[0], p[1], p[2], ok ? "ok" : "WRONG");

    // The front-end API: the same cube as a scene (settings as values, resolved around the
    // mesh), rendered by renderScene(); and the check report.
    tet::SceneSpec sceneSpec;
    sceneSpec.eye = spec.eye;
    sceneSpec.target = spec.target;
    sceneSpec.orthoHeight = 2.0;
    sceneSpec.width = sceneSpec.height = 16;
    sceneSpec.tf = tf;
    sceneSpec.unitDistance = unitDistance;
    const tet::Scene scene = tet::resolveSceneFor(mesh, "cube", sceneSpec);
    const tet::RenderResult result = tet::renderScene(scene, mesh);
    const bool sameImage = result.image.rgba == image.rgba;
    const nlohmann::json report = tet::meshReportJson("cube", tet::checkMesh(mesh, {}));
    const bool valid = report.at("valid").get<bool>() && report.at("tets") == mesh.tetCount();
    std::printf("consumer: renderScene %s, check %s\n", sameImage ? "same image" : "DIFFERENT",
                valid ? "VALID" : "INVALID");
    ok = ok && sameImage && valid;

    // Image files, through the installed image plugin: written as 8-bit PNG over a black
    // background (which leaves the premultiplied colour C) and read back, the pixel within
    // half a level of what was rendered.
    tet::writeImage("consumer.png", image, glm::dvec3(0.0), false);
    const tet::Image back = tet::readImage("consumer.png");
    bool sameFile = back.width == image.width && back.height == image.height;
    for (int c = 0; c < 3 && sameFile; ++c)
      sameFile = std::abs(back.pixel(6, 7)[c] - p[c]) <= 0.5f / 255.0f + 1e-6f;
    std::printf("consumer: image file %s\n", sameFile ? "read back" : "DIFFERENT");
    ok = ok && sameFile;
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 2;
  }
}
