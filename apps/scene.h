// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "apps/cli.h"
#include "io/mesh_reader.h"
#include "mesh/tet_mesh.h"
#include "render/camera.h"
#include "render/image.h"
#include "render/integrator.h"
#include "render/renderer.h"
#include "render/segment_source.h"
#include "render/transfer_function.h"

namespace tet {

/// Everything a render needs, parsed from the docs/conventions.md §8 options shared by `render`,
/// `bench` and `compare`, with the mesh loaded.
struct Scene {
  std::string meshLabel;  ///< the file name, or "default scene"
  TetMesh mesh;
  TransferFunction tf = TransferFunction::ramp(0.0, 1.0);
  CameraSpec camera;
  BackendKind backend = BackendKind::kWalk;
  IntegratorSettings integrator;
  RenderSettings render;
  SourceOptions source;
  glm::dvec3 background{0.0};
  int threads = 0;  ///< 0: all cores
  double loadSeconds = 0.0;
};

/// The options of docs/conventions.md §8 shared by every subcommand that renders.
std::vector<cli::OptionSpec> sceneOptionSpecs();

/// The reader options (--field, --dims, --type, --split, --spacing, --origin) from `args`.
/// Throws std::runtime_error naming the option at fault.
MeshReadOptions meshReadOptions(const cli::Args& args);

/// Memory a render takes per pixel beyond the mesh and the backend: the image (C, A as
/// floats), the float copy handed to the image writer, and the writer's own buffer.
inline constexpr uint64_t kRenderBytesPerPixel = 3 * kImageBytesPerPixel;

/// The --size option (default 512x512), refused before any work with the size and the bytes
/// it would need when a render of that size cannot fit in the memory available.
std::pair<int, int> imageSizeOption(const cli::Args& args);

/// Loads the mesh (positional argument 0, or the default scene) and applies the options.
/// Throws std::runtime_error naming the option or file at fault; checks --size
/// (imageSizeOption) before loading anything.
Scene loadScene(const cli::Args& args);

/// Applies every option of `args` but the mesh (transfer function, camera, backend,
/// integrator, …) to `scene`, with the defaults taken from a mesh of these `bounds` and
/// scalar range (the default scene's own when `isDefault`). loadScene() calls it with the
/// mesh it loaded; under MPI each process holds one region and passes the whole mesh's.
void applySceneOptions(const cli::Args& args, bool isDefault, const Bounds& bounds,
                       double scalarMin, double scalarMax, Scene& scene);

/// A camera that shows the whole of `bounds`: looking at its centre from `direction`
/// (target → eye), far enough that its bounding sphere fits the field of view.
CameraSpec fitCamera(const Bounds& bounds, const glm::dvec3& direction, const glm::dvec3& up,
                     double fovDeg, int width, int height);

}  // namespace tet
