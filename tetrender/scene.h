// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "io/mesh_reader.h"
#include "mesh/bounds.h"
#include "mesh/enum_names.h"
#include "mesh/tet_mesh.h"
#include "render/camera.h"
#include "render/integrator.h"
#include "render/renderer.h"
#include "render/segment_source.h"
#include "render/transfer_function.h"

namespace tet {

/// Camera presets around a mesh's bounds, named as ParaView's "set view direction" buttons:
/// `+x` looks along +X (the eye on the −X side), with +Z up for ±x and ±y and +Y up for ±z;
/// `iso` looks along (−1, −1, −1) with +Z up. The mesh default (no preset) is `-z`.
enum class ViewPreset { kPlusX, kMinusX, kPlusY, kMinusY, kPlusZ, kMinusZ, kIso };
inline constexpr EnumName<ViewPreset> kViewPresetNames[] = {
    {ViewPreset::kPlusX, "+x"},  {ViewPreset::kMinusX, "-x"}, {ViewPreset::kPlusY, "+y"},
    {ViewPreset::kMinusY, "-y"}, {ViewPreset::kPlusZ, "+z"},  {ViewPreset::kMinusZ, "-z"},
    {ViewPreset::kIso, "iso"}};

/// The direction a preset looks in, and its up vector.
std::pair<glm::dvec3, glm::dvec3> viewPresetDirection(ViewPreset preset);

/// Everything a render needs, as values: what a scene file holds, what the command line and
/// the Python module fill in. Unset optionals take the documented defaults when the scene is
/// resolved (docs/conventions.md §8). Relative paths are taken as they are (a scene file
/// resolves its own against its folder when it is read).
struct SceneSpec {
  std::string mesh;  ///< file to read; empty: the embedded default scene
  MeshReadOptions read;
  std::optional<TransferFunction> tf;  ///< inline; wins over tfPath
  std::optional<std::string> tfPath;   ///< a ParaView preset JSON file
  std::optional<ViewPreset> view;      ///< camera preset; eye/target/up below override it
  std::optional<glm::dvec3> eye, target, up;
  double fovDeg = 30.0;
  std::optional<double> orthoHeight;  ///< set: an orthographic camera this high
  int width = 512, height = 512;
  BackendKind backend = BackendKind::kWalk;
  IntegratorKind integrator = IntegratorKind::kExact;
  int samples = 8;
  int tableSize = 128;
  std::optional<double> unitDistance;  ///< default: bounding-box diagonal / 100
  glm::dvec3 background{0.0};
  double termination = 1.0 / 512.0;
  bool cull = true;
  SimdChoice simd = SimdChoice::kAuto;
  int threads = 0;  ///< 0: all cores
  bool legend = false;  ///< draw a colour legend on the image (tetrender/legend.h)
  int orbit = 0;        ///< > 0: that many frames around the target (tetrender/animation.h)
  int fps = 24;         ///< frames a second of a movie
};

/// A scene resolved and loaded: the mesh, and every setting with its default applied.
struct Scene {
  std::string meshLabel;  ///< the file name, or "default scene (…)"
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
  bool legend = false;    ///< renderScene() draws a colour legend of `tf` on the image
  std::string fieldName;  ///< the scalar's name: the legend's title (empty: none)
};

/// Memory a render takes per pixel beyond the mesh and the backend: the image (C, A as
/// floats), the float copy handed to the image writer, and the writer's own buffer.
inline constexpr uint64_t kRenderBytesPerPixel = 3 * kImageBytesPerPixel;

/// Refuses an image size that is not positive, or whose render cannot fit in the memory
/// available, before any work (OptionError "size").
void checkImageSize(int width, int height);

/// Memory the backends' per-mesh structures (face neighbours, culling flags, bounding
/// volume hierarchies) take at most beyond the mesh itself: measured on the default scene
/// without culling at commit e4d78ab (bvh 112 bytes a tet, walk 67, projection under 25),
/// rounded up; the walk needs less since it holds no copy of the mesh (about 45 with its
/// build's temporaries), the bvh backend's 112 still sets the bound.
inline constexpr uint64_t kStructureBytesPerTet = 128;
inline constexpr uint64_t kStructureBytesPerVertex = 32;

/// Refuses a mesh whose render structures cannot fit in the memory available, before any
/// of them is built: std::runtime_error, one line naming `label`, its size and the bytes.
void checkMeshMemory(const TetMesh& mesh, const std::string& label);

/// Checks the settings of `spec` that need no mesh (sizes, counts, ranges). Throws
/// OptionError naming the setting (the keys of docs/conventions.md §8's scene file).
void validateSceneSpec(const SceneSpec& spec);

/// Reads a mesh file as loadScene() does (io/mesh_reader.h readMesh), and counts it.
TetMesh readSceneMesh(const std::string& path, const MeshReadOptions& options);

/// How many mesh files this process has read through loadScene() and readSceneMesh()
/// (`--stats` "mesh_reads": an orbit reads its mesh once).
uint64_t meshReadCount();

/// Reads the mesh of `spec` (or builds the default scene) and resolves the rest
/// (resolveScene). Throws std::runtime_error naming the file at fault, or OptionError.
Scene loadScene(const SceneSpec& spec);

/// Resolves `spec` around a mesh the caller already has (the Python module's numpy mesh);
/// `spec.mesh` only labels it. `isDefaultScene` selects the default scene's transfer
/// function and camera.
Scene resolveScene(TetMesh mesh, std::string label, const SceneSpec& spec,
                   bool isDefaultScene = false);

/// The same without taking the mesh: every setting resolved for `mesh` (its bounds, its
/// scalar range), the Scene's own mesh left empty. Render it with renderScene(scene, mesh).
Scene resolveSceneFor(const TetMesh& mesh, std::string label, const SceneSpec& spec,
                      bool isDefaultScene = false);

/// The same from the extent alone — the bounds and scalar range that the defaults (camera,
/// ramp, unit distance) are taken from — for a process that holds only part of the mesh
/// (sort-last rendering over MPI).
Scene resolveSceneForExtent(const Bounds& bounds, double scalarMin, double scalarMax,
                            std::string label, const SceneSpec& spec, bool isDefaultScene = false);

/// A camera that shows the whole of `bounds`: looking at its centre from `direction`
/// (target → eye), far enough that its bounding sphere fits the field of view.
CameraSpec fitCamera(const Bounds& bounds, const glm::dvec3& direction, const glm::dvec3& up,
                     double fovDeg, int width, int height);

/// Limits oneTBB's worker threads while it lives (0: all cores).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;
  int threads() const { return m_threads; }

 private:
  struct Impl;
  int m_threads;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace tet
