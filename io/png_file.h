// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace tet {

/// The bytes of an 8-bit RGB PNG file (IHDR, a tEXt chunk per text, IDAT, IEND), encoded with
/// zlib alone: the image every render writes unless told otherwise, written without loading
/// OpenImageIO, whose ~260 shared libraries take 0.3–1.8 s to link on a small machine — more
/// than loading, preparing and tracing a million-tet frame. `rgb` holds 3 floats per pixel,
/// row 0 at the top; each is quantised as OpenImageIO quantises a float for an 8-bit file
/// (round(clamp(v, 0, 1)·255), halves away from zero; NaN to 0), so the pixels are the ones
/// OpenImageIO's PNG writer gives (tested). Each row takes the PNG filter with the smallest
/// sum of absolute differences (the usual heuristic), and zlib compresses at level 6.
/// Texts are (keyword, value): the keyword 1–79 printable Latin-1 characters, no NUL in
/// either; the value's bytes are stored as they are (UTF-8 JSON, as OpenImageIO stores an
/// attribute). Throws std::invalid_argument for a bad size or text.
std::vector<uint8_t> encodePngRgb8(int width, int height, const float* rgb,
                                   const std::vector<std::pair<std::string, std::string>>& texts);

}  // namespace tet
