// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetrender/legend.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "io/image_io.h"

namespace tet {
namespace {

// A text's coverage mask and where its top left lies in the image.
struct PlacedText {
  TextMask mask;
  int x = 0, y = 0;
  PixelRect rect() const { return {x, y, x + mask.width, y + mask.height}; }
};

PixelRect unite(const PixelRect& a, const PixelRect& b) {
  if (a.width() <= 0 || a.height() <= 0) return b;
  if (b.width() <= 0 || b.height() <= 0) return a;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

PixelRect clip(const PixelRect& r, const Image& image) {
  return {std::clamp(r.x0, 0, image.width), std::clamp(r.y0, 0, image.height),
          std::clamp(r.x1, 0, image.width), std::clamp(r.y1, 0, image.height)};
}

// Opaque `colour` over the rectangle (clipped to the image).
void fill(Image& image, const PixelRect& rect, const glm::dvec3& colour) {
  const PixelRect r = clip(rect, image);
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      float* p = image.pixel(x, y);
      for (int c = 0; c < 3; ++c) p[c] = float(colour[c]);
      p[3] = 1.0f;
    }
}

// The text in `colour` over the image (premultiplied "over", coverage as alpha).
void blend(Image& image, const PlacedText& text, const glm::dvec3& colour) {
  const PixelRect r = clip(text.rect(), image);
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const float a = std::clamp(text.mask.at(x - text.x, y - text.y), 0.0f, 1.0f);
      if (a <= 0.0f) continue;
      float* p = image.pixel(x, y);
      for (int c = 0; c < 3; ++c) p[c] = (1.0f - a) * p[c] + a * float(colour[c]);
      p[3] = (1.0f - a) * p[3] + a;
    }
}

}  // namespace

std::vector<double> niceTicks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  // About five intervals; the step's leading digit 1, 2 or 5, switching at the geometric
  // means of neighbours (√2, √10, √50), gives 3.2 to 7.9 intervals: 3 to 8 ticks.
  const double raw = (hi - lo) / 5.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double lead = raw / magnitude;
  const double step = magnitude * (lead < std::sqrt(2.0)    ? 1.0
                                   : lead < std::sqrt(10.0) ? 2.0
                                   : lead < std::sqrt(50.0) ? 5.0
                                                            : 10.0);
  const double first = std::ceil(lo / step - 1e-9), last = std::floor(hi / step + 1e-9);
  for (double k = first; k <= last; k += 1.0) ticks.push_back(k == 0.0 ? 0.0 : k * step);
  return ticks;
}

std::string tickLabel(double value, const std::vector<double>& ticks) {
  if (value == 0.0) return "0";
  double largest = 0.0;
  for (double t : ticks) largest = std::max(largest, std::fabs(t));
  largest = std::max(largest, std::fabs(value));
  int digits = 6;
  if (ticks.size() >= 2) {
    const double step = ticks[1] - ticks[0];
    const int top = int(std::floor(std::log10(largest) + 1e-9));
    const int bottom = int(std::floor(std::log10(step) + 1e-9));
    digits = top - bottom + 1;
    // Whole numbers below a million in full ("250", not "2.5e+02").
    if (largest < 1e6) digits = std::max(digits, top + 1);
    digits = std::clamp(digits, 1, 15);
  }
  char text[64];
  std::snprintf(text, sizeof text, "%.*g", digits, value);
  return text;
}

LegendLayout drawLegend(Image& image, const TransferFunction& tf, const std::string& title,
                        const glm::dvec3& background) {
  LegendLayout layout;
  const int width = image.width, height = image.height;
  // Every length in hundredths of the image height (ParaView's scalar bar takes about half
  // of the view's height), each with a floor that keeps a small image's legend readable.
  const double u = height / 100.0;
  const auto scaled = [u](double hundredths, int least) {
    return std::max(least, int(std::lround(hundredths * u)));
  };
  layout.fontPixels = scaled(3.2, 8);
  const int barHeight = scaled(45.0, 8), columnWidth = scaled(2.2, 2), frame = scaled(0.25, 1),
            tickLength = scaled(1.0, 2), gap = scaled(0.8, 2), margin = scaled(3.0, 2);
  layout.checker = std::max(2, int(std::lround(columnWidth / 2.0)));

  // The colour map's range, as ParaView's scalar bar shows its lookup table's.
  layout.sBottom = tf.colorKnots().front().s;
  layout.sTop = tf.colorKnots().back().s;
  if (!(layout.sTop > layout.sBottom)) {
    layout.sBottom -= 0.5;
    layout.sTop += 0.5;
  }
  layout.ticks = niceTicks(layout.sBottom, layout.sTop);

  // White text over a dark background, black over a light one (relative luminance).
  const double luminance = 0.2126 * background.r + 0.7152 * background.g + 0.0722 * background.b;
  const glm::dvec3 ink = luminance < 0.5 ? glm::dvec3(1.0) : glm::dvec3(0.0);

  std::vector<PlacedText> labels;
  int labelWidth = 0;
  for (double t : layout.ticks) {
    labels.push_back({renderText(tickLabel(t, layout.ticks), layout.fontPixels)});
    labelWidth = std::max(labelWidth, labels.back().mask.width);
  }

  // Right to left from the margin: labels, ticks, frame, opacity column, colour column.
  const int right = width - margin;
  const int labelX = right - labelWidth;
  const int barRight = labelX - gap - tickLength - frame;
  const int barTop = (height - barHeight) / 2;
  layout.opacity = {barRight - columnWidth, barTop, barRight, barTop + barHeight};
  layout.colour = {barRight - 2 * columnWidth, barTop, barRight - columnWidth, barTop + barHeight};
  const PixelRect framed = {layout.colour.x0 - frame, barTop - frame, barRight + frame,
                            barTop + barHeight + frame};
  fill(image, framed, ink);
  layout.box = framed;

  const double range = layout.sTop - layout.sBottom;
  for (int y = std::max(barTop, 0); y < std::min(barTop + barHeight, height); ++y) {
    const double s = layout.sTop - (y + 0.5 - barTop) / barHeight * range;
    const glm::dvec3 c = tf.color(s);
    const double a = tf.opacity(s);
    for (int x = std::max(layout.colour.x0, 0); x < std::min(layout.opacity.x1, width); ++x) {
      float* p = image.pixel(x, y);
      glm::dvec3 value = c;
      if (x >= layout.opacity.x0) {
        const bool light =
            ((x - layout.opacity.x0) / layout.checker + (y - barTop) / layout.checker) % 2 == 0;
        value = a * c + (1.0 - a) * double(light ? kLegendCheckerLight : kLegendCheckerDark);
      }
      for (int k = 0; k < 3; ++k) p[k] = float(value[k]);
      p[3] = 1.0f;
    }
  }

  // Ticks and their labels, each label's digits centred on its tick (digits stand about
  // 0.73 em above the baseline in DejaVu Sans).
  for (size_t i = 0; i < layout.ticks.size(); ++i) {
    const double yTick = barTop + (layout.sTop - layout.ticks[i]) / range * barHeight;
    const int y = int(std::lround(yTick)) - frame / 2;
    const PixelRect tick = {barRight + frame, y, barRight + frame + tickLength, y + frame};
    fill(image, tick, ink);
    PlacedText& label = labels[i];
    label.x = labelX;
    label.y = int(std::lround(yTick + 0.365 * layout.fontPixels)) - label.mask.baselineY;
    blend(image, label, ink);
    layout.box = unite(layout.box, unite(tick, label.rect()));
    layout.labels = unite(layout.labels, label.rect());
  }

  // The title above the bar, left-aligned with it, moved left if it would pass the margin.
  if (!title.empty()) {
    PlacedText text{renderText(title, layout.fontPixels)};
    text.x = std::max(0, std::min(framed.x0, right - text.mask.width));
    text.y = framed.y0 - gap - text.mask.height;
    blend(image, text, ink);
    layout.title = text.rect();
    layout.box = unite(layout.box, layout.title);
  }
  layout.box = clip(layout.box, image);
  return layout;
}

}  // namespace tet
