// SPDX-License-Identifier: AGPL-3.0-or-later
// libFuzzer target for the TetGen .node/.ele/.face reader. The input holds up to three
// files separated by NUL bytes: node, ele, face. Any input must give a mesh or a
// std::runtime_error, never a crash, hang or giant allocation; and the records parsed in
// tiny parallel pieces, with and without the fast paths, must give the same files or the
// same error as the generic path one record at a time (what a text this small gets).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include "io/tetgen_files.h"

namespace {

// The files, or the error, as one comparable string of bytes.
std::string outcome(std::string_view node, std::string_view ele, std::string_view face,
                    const tet::TextReader::RecordTuning& tuning) {
  try {
    const tet::TetGenFiles f =
        tet::parseTetGen(node, ele, face, "fuzz.node", "fuzz.ele", "fuzz.face", tuning);
    std::string out = "files " + std::to_string(f.firstIndex) + "\n";
    const auto bytes = [&](const void* data, size_t size) {
      out.append(static_cast<const char*>(data), size);
    };
    bytes(f.points.data(), f.points.size() * sizeof(f.points[0]));
    bytes(f.tets.data(), f.tets.size() * sizeof(f.tets[0]));
    bytes(f.faces.data(), f.faces.size() * sizeof(f.faces[0]));
    for (const auto& field : f.fields) {
      out += field.name + "\n";
      bytes(field.values.data(), field.values.size() * sizeof(double));
    }
    return out;
  } catch (const std::runtime_error& e) {
    return std::string("error ") + e.what();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view all(reinterpret_cast<const char*>(data), size);
  std::string_view parts[3];
  for (int k = 0; k < 3; ++k) {
    const size_t nul = k < 2 ? all.find('\0') : std::string_view::npos;
    parts[k] = all.substr(0, nul);
    if (nul == std::string_view::npos) break;
    all.remove_prefix(nul + 1);
  }
  const std::string oneByOne = outcome(parts[0], parts[1], parts[2], {});
  for (size_t piece : {1, 5}) {
    for (bool fast : {true, false}) {
      tet::TextReader::RecordTuning tuning;
      tuning.pieceBytes = piece;
      tuning.fastRecords = fast;
      if (outcome(parts[0], parts[1], parts[2], tuning) != oneByOne) std::abort();
    }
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
