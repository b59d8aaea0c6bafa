// SPDX-License-Identifier: AGPL-3.0-or-later
// libFuzzer target for the TetGen .node/.ele/.face reader. The input holds up to three
// files separated by NUL bytes: node, ele, face. Any input must give a mesh or a
// std::runtime_error, never a crash, hang or giant allocation.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "io/tetgen_files.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view all(reinterpret_cast<const char*>(data), size);
  std::string_view parts[3];
  for (int k = 0; k < 3; ++k) {
    const size_t nul = k < 2 ? all.find('\0') : std::string_view::npos;
    parts[k] = all.substr(0, nul);
    if (nul == std::string_view::npos) break;
    all.remove_prefix(nul + 1);
  }
  try {
    tet::TetGenFiles files =
        tet::parseTetGen(parts[0], parts[1], parts[2], "fuzz.node", "fuzz.ele", "fuzz.face");
    const tet::TetMesh mesh = tet::tetGenToMesh(std::move(files), "", "fuzz.node");
    (void)mesh.totalVolume();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
