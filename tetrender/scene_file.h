// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>

#include "io/image_io.h"
#include "tetrender/scene.h"

namespace tet {

/// Scene files (docs/conventions.md §8): one JSON object whose keys are the render options'
/// names with `_` for `-` —
///   "mesh", "field", "dims" ("64x64x64"), "type", "split", "spacing", "origin",
///   "tf" (a ParaView preset object inline, or the path of a preset file),
///   "view", "eye", "target", "up", "fov", "ortho_height", "size" ([w, h] or "WxH"),
///   "backend", "integrator", "samples", "table_size", "unit_distance", "background",
///   "termination", "cull", "threads", "legend", "orbit", "fps", and for surfaces meshed on
///   the fly "quality", "max_volume", "keep_boundary" (as `tetrender mesh` takes them).
/// Every key is optional; paths are relative to the scene file's folder. An unknown key or a
/// value of the wrong kind is an error naming the file and the key.

/// Reads a scene file, or the scene stored in an image (readImageScene()): a file whose name
/// ends in `.json`, or whose first character other than white space is `{`, is a scene file;
/// any other file is read as an image. Throws std::runtime_error "FILE: key: what is wrong".
SceneSpec readSceneFile(const std::string& path);

/// tetrender's version, "MAJOR.MINOR.PATCH".
const char* tetrenderVersion();

/// The names of the texts an image's metadata keeps its scene under (sceneImageTexts()).
inline constexpr const char* kImageSceneKey = "tetrender:scene";
inline constexpr const char* kImageVersionKey = "tetrender:version";

/// The metadata that makes an image reproducible: its scene file (sceneJson() with every path
/// absolute, as resolved when the image was rendered, so that it holds wherever the image is
/// moved to) and the version of tetrender that rendered it.
ImageTexts sceneImageTexts(const SceneSpec& spec, const Scene& scene);

/// A scene as an image keeps it.
struct StoredScene {
  std::string json;     ///< the scene file's text
  std::string version;  ///< of the tetrender that rendered it; empty if not recorded
};

/// The scene stored in the image `path`. Throws std::runtime_error naming the file when it is
/// not an image, or holds no scene.
StoredScene readImageScene(const std::string& path);

/// Parses scene-file text; relative paths are taken against `baseDir`.
SceneSpec parseSceneJson(const std::string& text, const std::string& source,
                         const std::string& baseDir);

/// The scene file that reproduces `scene` as rendered: the mesh and reader settings of
/// `spec`, and every resolved value of `scene` (camera, transfer function inline, unit
/// distance, ...). Paths are written relative to `baseDir` (the folder of the file it goes
/// into) when they can be; an empty `baseDir` writes them absolute.
std::string sceneJson(const SceneSpec& spec, const Scene& scene, const std::string& baseDir);

/// Writes sceneJson() to `path` atomically (nothing is left half-written on failure).
void writeSceneFile(const std::string& path, const SceneSpec& spec, const Scene& scene);

}  // namespace tet
