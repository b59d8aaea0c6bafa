// SPDX-License-Identifier: AGPL-3.0-or-later
#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "render/image.h"
#include "render/transfer_function.h"

namespace tet {

/// A rectangle of pixels, [x0, x1) × [y0, y1), row 0 at the top.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

/// The two greys (linear) of the checkerboard the opacity column shows α over.
inline constexpr float kLegendCheckerLight = 0.8f, kLegendCheckerDark = 0.45f;

/// Where drawLegend() put each part of a colour legend, in pixels of the image.
struct LegendLayout {
  PixelRect box;      ///< every pixel the legend changes lies inside
  PixelRect colour;   ///< the bar's left column: c(s), opaque
  PixelRect opacity;  ///< the bar's right column: c(s) with opacity α(s) over a checkerboard
  PixelRect title;    ///< the field name, above the bar
  PixelRect labels;   ///< the tick labels, right of the bar
  int checker = 1;    ///< the checkerboard's square, in pixels (from the column's top left)
  /// The scalar at the bottom and the top edge of the bar: the colour map's range. Row y of
  /// the bar shows s = sTop − (y + ½ − colour.y0) / colour.height() · (sTop − sBottom).
  double sBottom = 0.0, sTop = 1.0;
  std::vector<double> ticks;  ///< the values labelled, ascending
  int fontPixels = 0;         ///< the text's size (em), scaled with the image height
};

/// Round values for a scale over [lo, hi] (lo < hi): the multiples of a step 1, 2 or 5 × 10^k
/// chosen so that 4 to 8 of them fall in the range, ascending.
std::vector<double> niceTicks(double lo, double hi);

/// A tick's label: as many significant digits as the step needs and no more ("0.2", "250",
/// "1.5e+06"); never "-0".
std::string tickLabel(double value, const std::vector<double>& ticks);

/// Draws a colour legend (scalar bar) of `tf` onto `image`, placed as ParaView places its
/// default one: a vertical bar at the right edge, vertically centred, the low values at the
/// bottom; its colours c(s) in the left column and the same colours with the opacity α(s)
/// over a checkerboard in the right column; tick labels at round values (niceTicks()) right of
/// it and `title` (the field's name; none when empty) above it. Every size scales with the
/// image height, so that it reads alike at 512² and at 2048². The text, white over a dark
/// background and black over a light one, goes through a font renderer (io/image_io.h:
/// renderText()). Drawn on the final image, premultiplied: the legend's pixels are opaque.
/// Pixels outside the returned layout's box are left as they are. Throws std::runtime_error
/// when the text cannot be rendered (the font missing).
LegendLayout drawLegend(Image& image, const TransferFunction& tf, const std::string& title,
                        const glm::dvec3& background);

}  // namespace tet
