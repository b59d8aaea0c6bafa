// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <string>

#include "render/image.h"

namespace tet {

/// Throws std::runtime_error unless OpenImageIO can write `path`'s format and its folder
/// exists: checked before rendering, so that a bad --out costs nothing.
void checkImageWritable(const std::string& path);

/// Writes an image through OpenImageIO, format from the extension (docs/conventions.md §6): linear
/// values, 8-bit for PNG and the like, float for EXR. Without alpha: C + T·background; with alpha:
/// (C, A) premultiplied. Written to a temporary file in the same folder and renamed, so a
/// failure never leaves a half-written or clobbered file.
void writeImage(const std::string& path, const Image& image, const glm::dvec3& background,
                bool alpha);

/// Reads an image's RGB as linear floats in [0,1] (for tests and the bench tool).
Image readImage(const std::string& path);

}  // namespace tet
