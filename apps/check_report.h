// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "mesh/mesh_check.h"

namespace tet {

/// The report of `tetrender check` as JSON, as `check --json` writes it and the Python
/// module's `Mesh.check()` returns it. `label` names the mesh.
nlohmann::json meshReportJson(const std::string& label, const MeshReport& report);

}  // namespace tet
