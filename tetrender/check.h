// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "mesh/mesh_check.h"

namespace tet {

/// The report of `tetrender check` as text: orientation, quality, topology, scalars, and
/// VALID or INVALID with the defect count. `label` names the mesh.
void printMeshReport(std::ostream& out, const std::string& label, const MeshReport& report);

/// The same as JSON, as `check --json` writes it and the Python module's `Mesh.check()`
/// returns it (docs/conventions.md §8).
nlohmann::json meshReportJson(const std::string& label, const MeshReport& report);

}  // namespace tet
