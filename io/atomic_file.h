// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <filesystem>

namespace tet {

/// A temporary name in the same folder as `target` (so that the final rename is atomic),
/// keeping its file name and extension at the end (writers pick formats by extension).
std::filesystem::path temporaryBeside(const std::filesystem::path& target);

/// Renames the finished temporary `tmp` over `target`; on failure removes `tmp` and throws
/// std::runtime_error naming `target`. Together with temporaryBeside(): a failed write never
/// leaves a half-written file or clobbers an existing one.
void commitTemporary(const std::filesystem::path& tmp, const std::filesystem::path& target);

}  // namespace tet
