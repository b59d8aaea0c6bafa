// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include "mesh/tet_mesh.h"
#include "render/camera.h"
#include "render/transfer_function.h"

namespace tet {

/// How reports name the default scene.
inline constexpr const char* kDefaultSceneLabel = "default scene (fuel 64³, alt5)";

/// The scene `tetrender render` shows with no mesh: the fuel injection volume (64³ uint8,
/// shipped in meshes/ and compiled into the binary), split alt5, with a transfer function
/// that shows its structure and an oblique camera.
TetMesh defaultSceneMesh();
TransferFunction defaultSceneTransferFunction();
/// The default scene's camera: oblique, from above, framing the jet.
CameraSpec defaultSceneCamera(int width, int height, double fovDeg);

}  // namespace tet
