// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>

#include "tetrender/scene.h"

namespace tet {

/// Scene files (docs/conventions.md §8): one JSON object whose keys are the render options'
/// names with `_` for `-` —
///   "mesh", "field", "dims" ("64x64x64"), "type", "split", "spacing", "origin",
///   "tf" (a ParaView preset object inline, or the path of a preset file),
///   "view", "eye", "target", "up", "fov", "ortho_height", "size" ([w, h] or "WxH"),
///   "backend", "integrator", "samples", "table_size", "unit_distance", "background",
///   "termination", "cull", "threads", and for surfaces meshed on the fly "quality",
///   "max_volume", "keep_boundary" (as `tetrender mesh` takes them).
/// Every key is optional; paths are relative to the scene file's folder. An unknown key or a
/// value of the wrong kind is an error naming the file and the key.

/// Reads a scene file. Throws std::runtime_error "FILE: key: what is wrong".
SceneSpec readSceneFile(const std::string& path);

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
