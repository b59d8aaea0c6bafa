// SPDX-License-Identifier: AGPL-3.0-or-later
// libFuzzer target: any bytes as a VTK XML file (.vtu or .vts). Bad input may only ever throw
// std::runtime_error or std::invalid_argument; anything else (a crash, a sanitizer report,
// std::bad_alloc from a lying header, a hang) is a finding.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "io/vtk_xml.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    tet::VtkDataset dataset = tet::parseVtkXml(data, size, "fuzz.vtu");
    const tet::TetMesh mesh =
        tet::vtkDatasetToTetMesh(std::move(dataset), "", tet::GridSplit::kAlt5, "fuzz.vtu");
    (void)mesh.totalVolume();
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
