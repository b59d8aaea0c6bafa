// SPDX-License-Identifier: AGPL-3.0-or-later
// Image: an image that cannot fit in memory is refused before anything is allocated, with
// a message naming its size and the bytes it needs.
#include "render/image.h"

#include <gtest/gtest.h>

#include <climits>
#include <stdexcept>
#include <string>

namespace tet {
namespace {

TEST(Image, SmallImageIsBlackAndTransparent) {
  const Image image(3, 2);
  ASSERT_EQ(image.rgba.size(), 3u * 2 * 4);
  for (float v : image.rgba) EXPECT_EQ(v, 0.0f);
  EXPECT_EQ(Image(0, 5).rgba.size(), 0u);
}

TEST(Image, NegativeSizeIsAnError) { EXPECT_THROW(Image(-1, 4), std::invalid_argument); }

TEST(Image, MemoryIsKnownOnThisSystem) {
  const auto available = availableMemoryBytes();
  ASSERT_TRUE(available.has_value());
  EXPECT_GT(*available, uint64_t(1) << 20);
}

// 2147483647² pixels of 16 bytes: more than 2^64 bytes, which no machine has (and whose
// byte count must not wrap round to a small number).
TEST(Image, TooLargeForMemoryIsRefusedWithItsSize) {
  try {
    const Image image(INT_MAX, INT_MAX);
    FAIL() << "an image of " << image.rgba.size() << " floats was allocated";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("2147483647x2147483647"), std::string::npos) << what;
    EXPECT_NE(what.find("bytes"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Image, RequireMemoryPassesSmallAndRefusesHugeAmounts) {
  EXPECT_NO_THROW(requireMemory(1024, "a kilobyte"));
  try {
    requireMemory(UINT64_MAX, "everything");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("everything needs 18446744073709551615 bytes"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tet
