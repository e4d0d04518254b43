// lmvg::ShapeOf: principal-axis spreads of an LMVG's wall points.

#include "core/lmvg/shape.h"

#include <cmath>

#include <gtest/gtest.h>

namespace roomcat::lmvg {
namespace {

// A node at `p` with one sub-part of `length` at the same point.
Node At(double x, double y, double length = 0.1) {
  Node n;
  n.position = {x, y};
  n.subparts.push_back({.midpoint = {x, y}, .length = length});
  return n;
}

TEST(ShapeTest, ALongNarrowRectangleHasAMajorAxisAlongItsLength) {
  // Wall points on the two long sides of a 10 m × 1 m corridor, rotated by
  // 30°: the spread along the corridor is that of a uniform 10 m segment
  // (10/√12 ≈ 2.887 m), across it ±0.5 m (0.5 m).
  std::vector<Node> nodes;
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  for (int i = 0; i <= 1000; ++i) {
    const double along = -5.0 + 10.0 * i / 1000;
    for (double across : {-0.5, 0.5})
      nodes.push_back(At(3 + c * along - s * across, -2 + s * along + c * across));
  }
  auto shape = ShapeOf(Graph(nodes));
  ASSERT_TRUE(shape.ok()) << shape.status().ToString();
  EXPECT_NEAR(shape->major, 10.0 / std::sqrt(12.0), 0.01);
  EXPECT_NEAR(shape->minor, 0.5, 1e-3);
}

TEST(ShapeTest, SubPartsAreWeightedByLength) {
  // Two wall points 2 m apart; the right one three times as long: weighted
  // mean at x = 0.5, spread √(0.25·1.5² + 0.75·0.5²) = √0.75.
  auto shape = ShapeOf(Graph({At(-1, 0, 0.1), At(1, 0, 0.3)}));
  ASSERT_TRUE(shape.ok());
  EXPECT_NEAR(shape->major, std::sqrt(0.75), 1e-9);
  EXPECT_DOUBLE_EQ(shape->minor, kMinShapeSpread);  // collinear
}

TEST(ShapeTest, AGraphWithoutSubPartsUsesItsNodePositions) {
  Node a, b;
  a.position = {0, 0};
  b.position = {0, 4};
  auto shape = ShapeOf(Graph({a, b}));
  ASSERT_TRUE(shape.ok());
  EXPECT_NEAR(shape->major, 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(shape->minor, kMinShapeSpread);
}

TEST(ShapeTest, AnEmptyGraphIsRefusedByName) {
  auto shape = ShapeOf(Graph());
  ASSERT_FALSE(shape.ok());
  EXPECT_NE(shape.status().message().find("no node"), std::string::npos);
}

}  // namespace
}  // namespace roomcat::lmvg
