// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render/transfer_function.h"

#include <gtest/gtest.h>

namespace tet {
namespace {

TEST(TransferFunction, InterpolatesLinearlyAndClampsOutside) {
  const TransferFunction tf({{0, {0, 0, 0}}, {10, {1, 0.5, 0}}}, {{2, 0.2}, {4, 0.6}});
  EXPECT_NEAR(tf.color(5).r, 0.5, 1e-15);
  EXPECT_NEAR(tf.color(5).g, 0.25, 1e-15);
  EXPECT_EQ(tf.color(-3), glm::dvec3(0, 0, 0));
  EXPECT_EQ(tf.color(30), glm::dvec3(1, 0.5, 0));
  EXPECT_NEAR(tf.opacity(3), 0.4, 1e-15);
  EXPECT_EQ(tf.opacity(0), 0.2);
  EXPECT_EQ(tf.opacity(9), 0.6);
}

TEST(TransferFunction, DuplicateKnotIsAStepTakingTheUpperValueAtTheKnot) {
  const TransferFunction tf({{0, {1, 1, 1}}}, {{0, 0.0}, {1, 0.0}, {1, 0.8}, {2, 0.8}});
  EXPECT_EQ(tf.opacity(0.999), 0.0);
  EXPECT_EQ(tf.opacity(1.0), 0.8);
  EXPECT_EQ(tf.opacity(1.5), 0.8);
}

TEST(TransferFunction, MaxOpacityOverARangeSeesInteriorKnots) {
  const TransferFunction tf({{0, {1, 1, 1}}}, {{0, 0.0}, {1, 0.9}, {2, 0.0}, {5, 0.0}});
  EXPECT_NEAR(tf.maxOpacity(0.5, 1.5), 0.9, 1e-15);
  EXPECT_NEAR(tf.maxOpacity(1.5, 0.5), 0.9, 1e-15);
  EXPECT_EQ(tf.maxOpacity(2.0, 5.0), 0.0);
  EXPECT_NEAR(tf.maxOpacity(0.0, 0.5), 0.45, 1e-15);
}

TEST(TransferFunction, RejectsBadKnots) {
  EXPECT_THROW(TransferFunction({{1, {0, 0, 0}}, {0, {0, 0, 0}}}, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(TransferFunction({{0, {0, 2, 0}}}, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(TransferFunction({{0, {0, 0, 0}}}, {{0, -0.1}}), std::invalid_argument);
  EXPECT_THROW(TransferFunction({}, {{0, 0}}), std::invalid_argument);
}

TEST(TransferFunction, EqualWhenEveryKnotIsEqual) {
  // What the viewer's cache of the walk's per-transfer-function part is keyed by.
  const TransferFunction a({{0.0, {1, 0, 0}}, {1.0, {0, 0, 1}}}, {{0.0, 0.0}, {1.0, 0.5}});
  EXPECT_TRUE(a == TransferFunction(a.colorKnots(), a.opacityKnots()));
  EXPECT_FALSE(a == TransferFunction(a.colorKnots(), {{0.0, 0.0}, {1.0, 0.25}}));
  EXPECT_FALSE(a == TransferFunction({{0.0, {1, 0, 0}}, {1.0, {0, 1, 1}}}, a.opacityKnots()));
  EXPECT_FALSE(a == TransferFunction(a.colorKnots(), {{0.0, 0.0}, {0.5, 0.5}, {1.0, 0.5}}));
  EXPECT_FALSE(a == TransferFunction::ramp(0.0, 1.0));
}

TEST(TransferFunction, BreakpointsAreTheSortedUnionOfKnots) {
  const TransferFunction tf({{0, {0, 0, 0}}, {3, {1, 1, 1}}}, {{1, 0}, {3, 1}, {3, 0.5}});
  EXPECT_EQ(tf.breakpoints(), (std::vector<double>{0, 1, 3}));
}

}  // namespace
}  // namespace tet
