// SPDX-License-Identifier: AGPL-3.0-or-later
#include "apps/default_scene.h"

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
  // 99.5% of the fuel volume is exactly 0 (air); the injected fuel spans 10..255. Air is
  // transparent, thin fuel a faint blue haze, dense fuel opaque yellow to red.
  return TransferFunction({{0.0, {0.05, 0.15, 0.6}},
                           {40.0, {0.1, 0.5, 0.9}},
                           {110.0, {0.2, 0.85, 0.4}},
                           {180.0, {1.0, 0.85, 0.1}},
                           {255.0, {0.9, 0.15, 0.05}}},
                          {{0.0, 0.0}, {8.0, 0.0}, {40.0, 0.08}, {110.0, 0.3}, {255.0, 0.9}});
}

glm::dvec3 defaultSceneViewDirection() { return glm::normalize(glm::dvec3(0.9, -1.0, 0.7)); }
glm::dvec3 defaultSceneUp() { return {0.0, 0.0, 1.0}; }

}  // namespace tet
