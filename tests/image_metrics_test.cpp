// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/image_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tet {
namespace {

TEST(ImageError, IsRmseOverRgbOfTheCompositedImages) {
  Image a(2, 1), b(2, 1);
  // Pixel 0: colour differs by 0.1 in red only. Pixel 1: same colour, A differs by 0.5,
  // which shows over a white background as 0.5 in every channel.
  a.pixel(0, 0)[0] = 0.3f, b.pixel(0, 0)[0] = 0.2f;
  a.pixel(1, 0)[3] = 0.5f;
  const ImageError black = imageError(a, b);
  EXPECT_NEAR(black.rmse, std::sqrt(0.01 / 6.0), 1e-7);
  EXPECT_NEAR(black.maxAbs, 0.1, 1e-7);
  const ImageError white = imageError(a, b, glm::dvec3(1.0));
  EXPECT_NEAR(white.rmse, std::sqrt((0.01 + 3 * 0.25) / 6.0), 1e-7);
  EXPECT_NEAR(white.maxLevels(), 127.5, 1e-4);
  EXPECT_EQ(imageError(a, a).rmse, 0.0);
}

TEST(ImageError, RejectsDifferentSizes) {
  EXPECT_THROW(imageError(Image(2, 2), Image(2, 3)), std::invalid_argument);
}

}  // namespace
}  // namespace tet
