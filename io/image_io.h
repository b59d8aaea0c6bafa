// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/image.h"

namespace tet {

/// Throws std::runtime_error unless OpenImageIO can write `path`'s format and its folder
/// exists: checked before rendering, so that a bad --out costs nothing.
void checkImageWritable(const std::string& path);

/// Named texts kept in an image file's metadata: (name, UTF-8 value).
using ImageTexts = std::vector<std::pair<std::string, std::string>>;

/// Writes an image, format from the extension (docs/conventions.md §6): linear values, 8-bit for
/// PNG and the like, float for EXR. Without alpha: C + T·background; with alpha: (C, A)
/// premultiplied. Through OpenImageIO, except a PNG without alpha: that one is encoded by this
/// library (io/png_file.h: no OpenImageIO to load, the same pixels); `PngEncoder::kPlugin`
/// makes OpenImageIO write it too (the test that the two agree). Written to a temporary file in
/// the same folder and renamed, so a failure never leaves a half-written or clobbered file.
/// `texts` go into the file's metadata: in PNG (a tEXt chunk each) and EXR (a string attribute
/// each) under their own names; in every other format, whose writers keep only the tags they
/// know, as one JSON object {name: value, …} in the ImageDescription tag.
enum class PngEncoder { kOwn, kPlugin };
void writeImage(const std::string& path, const Image& image, const glm::dvec3& background,
                bool alpha, const ImageTexts& texts = {}, PngEncoder png = PngEncoder::kOwn);

/// Reads an image's RGB as linear floats in [0,1] (for tests and the bench tool).
Image readImage(const std::string& path);

/// The text `name` that writeImage() stored in `path`'s metadata; nullopt when the image has
/// none. Throws std::runtime_error naming the file when it is not an image OpenImageIO reads.
std::optional<std::string> readImageText(const std::string& path, const std::string& name);

/// A line of text as coverage in [0, 1], row 0 at the top: the pen started at (originX,
/// baselineY), the left end of the text's baseline.
struct TextMask {
  int width = 0, height = 0;
  int originX = 0, baselineY = 0;
  std::vector<float> coverage;  ///< width·height values
  float at(int x, int y) const { return coverage[size_t(y) * width + x]; }
};

/// The font every text of an image is drawn in: DejaVu Sans, from Debian's fonts-dejavu-core.
inline constexpr const char* kTextFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Renders `text` in kTextFont, `pixelSize` pixels high (the font's em), through OpenImageIO's
/// text renderer (FreeType). Throws std::runtime_error when the font is missing or the text
/// cannot be rendered.
TextMask renderText(const std::string& text, int pixelSize);

}  // namespace tet
