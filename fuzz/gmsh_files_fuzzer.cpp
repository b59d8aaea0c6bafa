// SPDX-License-Identifier: AGPL-3.0-or-later
// libFuzzer target for the Gmsh .msh (2.2, 4.1; ASCII and binary) and Medit .mesh
// readers: an input starting with '$' is a .msh file, anything else a Medit file. Any
// input must give a mesh or a std::runtime_error, never a crash, hang or giant allocation.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "io/gmsh_files.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const bool msh = !bytes.empty() && bytes[0] == '$';
  try {
    tet::GmshMesh mesh =
        msh ? tet::parseGmsh(bytes, "fuzz.msh") : tet::parseMedit(bytes, "fuzz.mesh");
    (void)tet::meshRegions(mesh);
    const tet::TetMesh tets = tet::gmshToTetMesh(std::move(mesh), "", "fuzz.msh");
    (void)tets.totalVolume();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
