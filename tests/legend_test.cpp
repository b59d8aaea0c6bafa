// SPDX-License-Identifier: AGPL-3.0-or-later
// The colour legend (tetrender/legend.h): round ticks, the bar's colours and opacities at their
// heights against the transfer function written out by hand, text drawn, nothing outside the
// legend touched, the same at 512² and 2048², and a render with --legend equal to the render
// without it plus the legend.
#include "tetrender/legend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "tetrender/render.h"
#include "tetrender/scene.h"

namespace tet {
namespace {

// Red at 0, green at 10, blue at 20; opacity a ramp 0 → 1 over [0, 20].
TransferFunction threeColours() {
  return TransferFunction({{0.0, {1, 0, 0}}, {10.0, {0, 1, 0}}, {20.0, {0, 0, 1}}},
                          {{0.0, 0.0}, {20.0, 1.0}});
}
// The same by hand: the piecewise-linear colour and opacity of threeColours().
glm::dvec3 threeColoursAt(double s) {
  s = std::clamp(s, 0.0, 20.0);
  if (s <= 10.0) return {1.0 - s / 10.0, s / 10.0, 0.0};
  return {0.0, 1.0 - (s - 10.0) / 10.0, (s - 10.0) / 10.0};
}
double threeOpacityAt(double s) { return std::clamp(s / 20.0, 0.0, 1.0); }

// A background that differs from pixel to pixel, so that a pixel moved or touched shows.
Image gradient(int w, int h) {
  Image image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = image.pixel(x, y);
      p[0] = 0.1f * x / w;
      p[1] = 0.1f * y / h;
      p[2] = 0.05f;
      p[3] = 0.5f;
    }
  return image;
}

bool samePixel(const Image& a, const Image& b, int x, int y) {
  for (int c = 0; c < 4; ++c)
    if (a.pixel(x, y)[c] != b.pixel(x, y)[c]) return false;
  return true;
}

// Pixels of `rect` that differ between the two images.
int changedIn(const Image& a, const Image& b, const PixelRect& rect) {
  int n = 0;
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x) n += !samePixel(a, b, x, y);
  return n;
}

bool inside(const PixelRect& r, int w, int h) {
  return r.x0 >= 0 && r.y0 >= 0 && r.x1 <= w && r.y1 <= h && r.width() > 0 && r.height() > 0;
}

TEST(Legend, TicksAreRoundValuesInsideTheRange) {
  EXPECT_EQ(niceTicks(0.0, 1.0),
            (std::vector<double>{0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0}));
  EXPECT_EQ(niceTicks(0.0, 255.0), (std::vector<double>{0, 50, 100, 150, 200, 250}));
  EXPECT_EQ(niceTicks(-3.7, 12.1), (std::vector<double>{-2, 0, 2, 4, 6, 8, 10, 12}));
  EXPECT_EQ(niceTicks(0.2, 4.96), (std::vector<double>{1, 2, 3, 4}));
  EXPECT_TRUE(niceTicks(1.0, 1.0).empty());
  // Any range: 3 to 8 ticks, evenly spaced by 1, 2 or 5 × 10^k, all inside it.
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> exponent(-8.0, 8.0), unit(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const double scale = std::pow(10.0, exponent(rng));
    const double lo = unit(rng) * scale, hi = lo + std::fabs(unit(rng)) * scale + 1e-300;
    const std::vector<double> t = niceTicks(lo, hi);
    ASSERT_GE(t.size(), 3u) << lo << " " << hi;
    ASSERT_LE(t.size(), 8u) << lo << " " << hi;
    const double step = t[1] - t[0];
    const double lead = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    EXPECT_TRUE(std::fabs(lead - 1) < 1e-6 || std::fabs(lead - 2) < 1e-6 ||
                std::fabs(lead - 5) < 1e-6)
        << step;
    for (size_t k = 0; k < t.size(); ++k) {
      EXPECT_GE(t[k], lo - 1e-9 * step);
      EXPECT_LE(t[k], hi + 1e-9 * step);
      EXPECT_NEAR(t[k] / step, std::round(t[k] / step), 1e-6);  // a multiple of the step
      if (k > 0) EXPECT_NEAR(t[k] - t[k - 1], step, 1e-6 * step);
    }
  }
}

TEST(Legend, LabelsShowTheDigitsTheStepNeeds) {
  const auto tenths = niceTicks(0.0, 1.0);
  EXPECT_EQ(tickLabel(tenths[1], tenths), "0.2");
  EXPECT_EQ(tickLabel(tenths[3], tenths), "0.6");  // 0.6000000000000001 as shown
  EXPECT_EQ(tickLabel(tenths[5], tenths), "1");
  const auto bytes = niceTicks(0.0, 255.0);
  EXPECT_EQ(tickLabel(bytes[5], bytes), "250");
  EXPECT_EQ(tickLabel(bytes[0], bytes), "0");
  const auto negative = niceTicks(-3.7, 12.1);
  EXPECT_EQ(tickLabel(negative[0], negative), "-2");
  const auto big = niceTicks(1.0e6, 2.0e6);
  EXPECT_EQ(tickLabel(big[1], big), "1.2e+06");
  const auto small = niceTicks(0.0, 0.001);
  EXPECT_EQ(tickLabel(small[1], small), "0.0002");
}

// The legend of threeColours() on a gradient image of the size given.
void checkLegendAt(int size) {
  SCOPED_TRACE("image " + std::to_string(size) + "²");
  const TransferFunction tf = threeColours();
  const Image before = gradient(size, size);
  Image image = before;
  const LegendLayout l = drawLegend(image, tf, "Temperature", glm::dvec3(0.0));

  // Placed as ParaView's default: right edge, vertically centred, wholly inside the image.
  for (const PixelRect& r : {l.box, l.colour, l.opacity, l.title, l.labels})
    EXPECT_TRUE(inside(r, size, size)) << r.x0 << "," << r.y0 << " " << r.x1 << "," << r.y1;
  EXPECT_GT(l.colour.x0, size * 3 / 4);
  EXPECT_LT(size - l.box.x1, size / 20);
  EXPECT_NEAR(0.5 * (l.colour.y0 + l.colour.y1), 0.5 * size, 1.0);
  EXPECT_NEAR(l.colour.height(), 0.45 * size, 1.0);  // half the height, as ParaView's
  EXPECT_NEAR(l.fontPixels, 0.032 * size, 1.0);      // scaled with the image
  EXPECT_EQ(l.sBottom, 0.0);
  EXPECT_EQ(l.sTop, 20.0);
  EXPECT_EQ(l.ticks, (std::vector<double>{0, 5, 10, 15, 20}));

  // The bar's rows carry c(s) and α(s) of their height: bottom s = 0, top s = 20.
  const int h = l.colour.height();
  for (int i = 0; i <= 16; ++i) {
    const int y = l.colour.y0 + (h - 1) * i / 16;
    const double s = 20.0 - (y + 0.5 - l.colour.y0) / h * 20.0;
    const glm::dvec3 c = threeColoursAt(s);
    for (int x = l.colour.x0; x < l.colour.x1; ++x) {
      const float* p = image.pixel(x, y);
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(p[k], c[k], 1e-6) << "row " << y << " s " << s;
      ASSERT_EQ(p[3], 1.0f);
    }
    const double a = threeOpacityAt(s);
    for (int x = l.opacity.x0; x < l.opacity.x1; ++x) {
      const float* p = image.pixel(x, y);
      const glm::dvec3 overLight = a * c + (1 - a) * double(kLegendCheckerLight);
      const glm::dvec3 overDark = a * c + (1 - a) * double(kLegendCheckerDark);
      bool light = true, dark = true;
      for (int k = 0; k < 3; ++k) {
        light = light && std::fabs(p[k] - overLight[k]) < 1e-6;
        dark = dark && std::fabs(p[k] - overDark[k]) < 1e-6;
      }
      ASSERT_TRUE(light || dark) << "row " << y << " s " << s << ": " << p[0] << "," << p[1] << ","
                                 << p[2];
    }
  }
  // Green (s = 10) at mid-height, red at the bottom, blue at the top.
  const int mid = (l.colour.y0 + l.colour.y1) / 2, x = l.colour.x0;
  EXPECT_GT(image.pixel(x, mid)[1], 0.97f);
  EXPECT_GT(image.pixel(x, l.colour.y1 - 1)[0], 0.97f);
  EXPECT_GT(image.pixel(x, l.colour.y0)[2], 0.97f);
  // Where α < 1 the checkerboard shows through: both greys appear low in the column.
  std::set<float> greys;
  for (int y = l.opacity.y1 - 4 * l.checker; y < l.opacity.y1; ++y)
    greys.insert(image.pixel(l.opacity.x0, y)[0]);
  EXPECT_GE(greys.size(), 2u);

  // The text: glyphs drawn in the labels' and the title's rectangles, white over the dark
  // background, the title's letters about the font's size high.
  EXPECT_GT(changedIn(before, image, l.labels), l.fontPixels * l.fontPixels / 2);
  EXPECT_GT(changedIn(before, image, l.title), l.fontPixels * l.fontPixels);
  int inkTop = size, inkBottom = -1, bright = 0;
  for (int y = l.title.y0; y < l.title.y1; ++y)
    for (int x = l.title.x0; x < l.title.x1; ++x)
      if (image.pixel(x, y)[1] > 0.9f) {
        inkTop = std::min(inkTop, y);
        inkBottom = std::max(inkBottom, y);
        ++bright;
      }
  EXPECT_GT(bright, l.fontPixels * l.fontPixels / 2);
  EXPECT_GE(inkBottom - inkTop + 1, int(0.7 * l.fontPixels));  // "T" to the descender-less baseline

  // Nothing outside the legend's box changed.
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      if (!l.box.contains(x, y)) ASSERT_TRUE(samePixel(before, image, x, y)) << x << "," << y;
}

TEST(Legend, BarCarriesTheTransferFunctionAtItsHeightsAt512) { checkLegendAt(512); }
TEST(Legend, BarCarriesTheTransferFunctionAtItsHeightsAt2048) { checkLegendAt(2048); }

TEST(Legend, TextIsBlackOverALightBackground) {
  Image image(512, 512);
  for (size_t i = 0; i < image.rgba.size(); ++i)
    image.rgba[i] = 0.0f;  // transparent: background shows
  const LegendLayout l = drawLegend(image, threeColours(), "T", glm::dvec3(1.0));
  int dark = 0;
  for (int y = l.labels.y0; y < l.labels.y1; ++y)
    for (int x = l.labels.x0; x < l.labels.x1; ++x) {
      const float* p = image.pixel(x, y);
      // Composited over white: C + (1 − A)·1; black ink makes it dark.
      if (p[3] > 0.9f && p[0] + (1 - p[3]) < 0.2f) ++dark;
    }
  EXPECT_GT(dark, 50);
}

TEST(Legend, ARenderWithTheLegendIsTheRenderWithoutItPlusTheLegend) {
  SceneSpec spec;  // the default scene, 512²
  spec.threads = 2;
  Scene scene = loadScene(spec);
  const Image plain = renderScene(scene).image;
  scene.legend = true;
  const Image withLegend = renderScene(scene).image;
  Image expected = plain;
  const LegendLayout l = drawLegend(expected, scene.tf, scene.fieldName, scene.background);
  EXPECT_EQ(withLegend.rgba, expected.rgba);
  EXPECT_FALSE(scene.fieldName.empty());
  int outsideChanged = 0, insideChanged = 0;
  for (int y = 0; y < plain.height; ++y)
    for (int x = 0; x < plain.width; ++x)
      (l.box.contains(x, y) ? insideChanged : outsideChanged) +=
          !samePixel(plain, withLegend, x, y);
  EXPECT_EQ(outsideChanged, 0);  // bit-identical outside the legend
  EXPECT_GT(insideChanged, l.colour.width() * l.colour.height());
}

}  // namespace
}  // namespace tet
