// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace tet {

/// Peak resident memory of this process in MiB.
double peakRssMb();
/// The resident memory of this process now, in bytes, in anonymous pages (heap, stacks:
/// RssAnon), and in pages of files (the program's and its libraries' code and data:
/// RssFile); 0 if unknown.
uint64_t anonymousResidentBytes();
uint64_t fileResidentBytes();

/// Writes `json` to `path` (pretty-printed) via a temporary file and a rename, so a
/// failure never leaves a half-written file. Throws std::runtime_error on failure.
void writeJsonFile(const std::string& path, const nlohmann::json& json);
/// Writes `text` to `path` through a temporary beside it: nothing half-written on failure.
void writeTextFile(const std::string& path, const std::string& text);

}  // namespace tet
