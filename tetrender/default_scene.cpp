// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/default_scene.h"

#include "io/raw_volume.h"

// The fuel volume, embedded at build time (TET_FUEL_RAW is its absolute path).
__asm__(
    ".section .rodata\n"
    ".global tet_fuel_raw_begin\n"
    ".balign 16\n"
    "tet_fuel_raw_begin:\n"
    ".incbin \"" TET_FUEL_RAW
    "\"\n"
    ".global tet_fuel_raw_end\n"
    "tet_fuel_raw_end:\n"
    ".previous\n");
extern "C" const unsigned char tet_fuel_raw_begin[];
extern "C" const unsigned char tet_fuel_raw_end[];

namespace tet {

TetMesh defaultSceneMesh() {
  RawVolumeOptions options;
  options.split = GridSplit::kAlt5;
  return rawVolumeFromBytes(tet_fuel_raw_begin, size_t(tet_fuel_raw_end - tet_fuel_raw_begin),
                            GridDims{64, 64, 64}, RawType::kUint8, options,
                            "embedded fuel_64x64x64_uint8.raw");
}

TransferFunction defaultSceneTransferFunction() {
  // 97.5% of the fuel volume is exactly 0 (air); the injected fuel spans 1..255. Air is
  // transparent, thin fuel a blue haze, the dense jet green to yellow to red.
  return TransferFunction({{0.0, {0.05, 0.15, 0.6}},
                           {30.0, {0.1, 0.45, 0.95}},
                           {80.0, {0.15, 0.85, 0.55}},
                           {150.0, {1.0, 0.85, 0.1}},
                           {255.0, {0.95, 0.2, 0.05}}},
                          {{0.0, 0.0}, {6.0, 0.0}, {30.0, 0.25}, {80.0, 0.5}, {255.0, 1.0}});
}

CameraSpec defaultSceneCamera(int width, int height, double fovDeg) {
  CameraSpec spec;
  // Oblique, from above, framing the jet and its spray (the fuel fills the middle of the
  // 64³ box).
  spec.eye = {100.0, -40.0, 90.0};
  spec.target = {32.0, 32.0, 28.0};
  spec.up = {0.0, 0.0, 1.0};
  spec.fovDeg = fovDeg;
  spec.width = width;
  spec.height = height;
  return spec;
}

}  // namespace tet
