#include "core/laser/layer1.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "tests/core/laser/scan_fixtures.h"

namespace roomcat::laser {
namespace {

using testing::Box;
using testing::RayCast;
using testing::Rectangle;
using testing::Wall;

constexpr double kPi = std::numbers::pi;

TEST(Layer1Test, StraightWallGivesFragmentsOfFixedLengthFacingTheSensor) {
  const std::vector<Wall> wall = {{{-3.0, 1.0}, {3.0, 1.0}}};
  const auto scan = RayCast(wall, {});
  auto f = ExtractLayer1(scan.view());
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  ASSERT_GT(f->size(), 20u);
  for (const Fragment& g : *f) {
    EXPECT_NEAR(g.midpoint.y(), 1.0, 1e-6);
    EXPECT_NEAR(g.normal.y(), -1.0, 1e-6);  // toward the sensor at the origin
    EXPECT_DOUBLE_EQ(g.length, 0.10);
    EXPECT_EQ(g.orientation_bin, 13);  // normal at 270° → bin 13 of 18
  }
  // Consecutive fragments are ~0.10 m apart along the wall.
  for (std::size_t k = 1; k < f->size(); ++k) {
    if ((*f)[k].chain != (*f)[k - 1].chain) continue;
    EXPECT_NEAR(((*f)[k].midpoint - (*f)[k - 1].midpoint).norm(), 0.10, 0.03);
  }
}

TEST(Layer1Test, ChainsBreakAtJumpsAndNoReturns) {
  // Two walls at different depths: the jump between them splits the chain.
  const std::vector<Wall> walls = {{{-3.0, 1.0}, {0.0, 1.0}},
                                   {{0.0, 2.0}, {3.0, 2.0}}};
  auto f = ExtractLayer1(RayCast(walls, {}).view());
  ASSERT_TRUE(f.ok());
  int chains_near = -1, chains_far = -1;
  for (const Fragment& g : *f) {
    (g.midpoint.y() < 1.5 ? chains_near : chains_far) = g.chain;
  }
  EXPECT_NE(chains_near, chains_far);
  ASSERT_GE(chains_near, 0);
  ASSERT_GE(chains_far, 0);
}

TEST(Layer1Test, OrientationBinsCoverThreeSixtyDegreesInTwentyDegreeSteps) {
  EXPECT_EQ(OrientationBin({1, 0}, 18), 0);
  EXPECT_EQ(OrientationBin({0, 1}, 18), 4);   // 90°
  EXPECT_EQ(OrientationBin({-1, 0}, 18), 9);  // 180°
  EXPECT_EQ(OrientationBin({std::cos(-0.01), std::sin(-0.01)}, 18), 17);
}

TEST(Layer1Test, CurvatureIsZeroForAWallPositiveInsideACornerNegativeAtABox) {
  auto eta_of = [](const std::vector<Wall>& world, Eigen::Vector2d near) {
    auto f = ExtractLayer1(RayCast(world, {}).view());
    EXPECT_TRUE(f.ok());
    // The 5 consecutive fragments centred nearest `near`.
    std::size_t best = 0;
    for (std::size_t k = 0; k < f->size(); ++k) {
      if (((*f)[k].midpoint - near).norm() <
          ((*f)[best].midpoint - near).norm())
        best = k;
    }
    std::vector<const Fragment*> run;
    for (std::size_t k = best >= 2 ? best - 2 : 0;
         k < f->size() && run.size() < 5; ++k) {
      if ((*f)[k].chain == (*f)[best].chain) run.push_back(&(*f)[k]);
    }
    return Curvature(run);
  };
  const std::vector<Wall> wall = {{{-3.0, 1.0}, {3.0, 1.0}}};
  EXPECT_NEAR(eta_of(wall, {0.0, 1.0}), 0.0, 0.05);
  // A room corner seen from inside: the contour bends ~90° toward the sensor.
  const auto room = Rectangle(-2.0, -1.5, 1.5, 1.2);
  EXPECT_GT(eta_of(room, {1.5, 1.2}), 0.3);
  // The near corner of a box in the room bends away from the sensor.
  const auto box = Box({1.0, 1.0}, 0.3, 0.3, 0.0);
  EXPECT_LT(eta_of(box, {0.7, 0.7}), -0.3);
}

TEST(Layer1Test, InteriorTurnDoesNotDependOnTraversalDirection) {
  const Eigen::Vector2d d1(1, 0), n1(0, -1), d2(0, -1);
  const Eigen::Vector2d n2(-1, 0);
  const double forward = InteriorTurn(d1, n1, d2);
  const double backward = InteriorTurn(-d2, n2, -d1);
  EXPECT_NEAR(forward, kPi / 2, 1e-9);
  EXPECT_NEAR(backward, forward, 1e-9);
}

TEST(Layer1Test, NoisyAndDropoutScansGiveFiniteFragments) {
  auto world = Rectangle(-2.5, -2.0, 3.0, 2.5);
  testing::Append(&world, Box({1.0, 0.5}, 0.4, 0.25, 0.3));
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    auto spec = testing::NoisyHokuyo();
    spec.dropout = 0.2;
    auto f = ExtractLayer1(
        RayCast(world, {0.2, -0.3, 0.4 * seed}, spec, seed).view());
    ASSERT_TRUE(f.ok());
    EXPECT_GT(f->size(), 30u);
    for (const Fragment& g : *f) {
      ASSERT_TRUE(g.midpoint.allFinite() && g.normal.allFinite() &&
                  g.direction.allFinite());
      EXPECT_NEAR(g.normal.norm(), 1.0, 1e-9);
      EXPECT_GT(g.normal.dot(-g.midpoint), 0.0);
    }
  }
}

// docs/spec.md §4.1: a short run of lost beams inside a wall is bridged.
TEST(Layer1Test, ShortRunsOfLostBeamsDoNotCutAWall) {
  const std::vector<Wall> wall = {{{-3.0, 1.5}, {3.0, 1.5}}};
  const auto clean = RayCast(wall, {});
  auto whole = ExtractLayer1(clean.view());
  ASSERT_TRUE(whole.ok());
  // Fragments of the chain that holds most of them: where sampling is dense
  // enough (away from grazing incidence), the whole wall.
  auto longest = [](const std::vector<Fragment>& f) {
    std::vector<int> per_chain(f.empty() ? 0 : f.back().chain + 1, 0);
    for (const Fragment& g : f) ++per_chain[static_cast<std::size_t>(g.chain)];
    return per_chain.empty() ? 0 : *std::max_element(per_chain.begin(), per_chain.end());
  };
  const int clean_chains = whole->back().chain + 1;
  ASSERT_EQ(clean_chains, 1);
  // Every 7th beam lost, written as each value a driver may send.
  const float bad[] = {std::numeric_limits<float>::infinity(),
                       std::numeric_limits<float>::quiet_NaN(),
                       -std::numeric_limits<float>::infinity(), -1.0f, 0.0f,
                       1e6f};
  for (float v : bad) {
    SCOPED_TRACE(::testing::Message() << "lost beams = " << v);
    auto holed = clean;
    holed.spec.range_min = 0.0;  // a 0 is no return even then
    for (std::size_t i = 3; i < holed.ranges.size(); i += 7) holed.ranges[i] = v;
    auto f = ExtractLayer1(holed.view());
    ASSERT_TRUE(f.ok());
    for (const Fragment& g : *f) EXPECT_NEAR(g.midpoint.y(), 1.5, 0.01);
    // The wall stays one chain but where grazing incidence leaves too few
    // points per fragment (its far end).
    EXPECT_LE(f->back().chain + 1, 4);
    EXPECT_GE(longest(*f), 0.85 * longest(*whole));
    EXPECT_NEAR(static_cast<double>(f->size()), static_cast<double>(whole->size()),
                0.05 * whole->size());
    // The rule before issue 25 (max_gap_beams 0) cut the wall at every hole.
    Layer1Options old;
    old.max_gap_beams = 0;
    auto cut = ExtractLayer1(holed.view(), old);
    ASSERT_TRUE(cut.ok());
    EXPECT_LT(longest(*cut), 0.1 * longest(*whole));
  }
  // A run longer than max_gap_beams still ends the chain.
  auto long_gap = clean;
  // (beams 417-681 see the wall; 550 is at 73°)
  for (std::size_t i = 550; i < 555; ++i) long_gap.ranges[i] = std::nanf("");
  auto f = ExtractLayer1(long_gap.view());
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f->back().chain + 1, clean_chains + 1);
}

TEST(Layer1Test, ABridgedGapStillEndsAtADepthJump) {
  // Two walls at different depths with two lost beams at the step.
  const std::vector<Wall> walls = {{{-3.0, 1.0}, {0.0, 1.0}},
                                   {{0.0, 2.0}, {3.0, 2.0}}};
  auto scan = RayCast(walls, {});
  int step = -1;
  for (int i = 1; i < scan.view().size(); ++i) {
    if (std::abs(scan.ranges[i] - scan.ranges[i - 1]) > 0.3) step = i;
  }
  ASSERT_GT(step, 0);
  scan.ranges[step] = scan.ranges[step - 1] = std::nanf("");
  auto f = ExtractLayer1(scan.view());
  ASSERT_TRUE(f.ok());
  int near = -1, far = -1;
  for (const Fragment& g : *f) (g.midpoint.y() < 1.5 ? near : far) = g.chain;
  EXPECT_NE(near, far);
}

TEST(Layer1Test, AllNoReturnScanGivesNoFragments) {
  std::vector<float> ranges(682, std::numeric_limits<float>::quiet_NaN());
  ScanView v{-2.0, 0.006, 0.02, 5.6, ranges};
  auto f = ExtractLayer1(v);
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->empty());
}

TEST(Layer1Test, RejectsBadScanAndOptionsWithNamedField) {
  std::vector<float> ranges(10, 1.0f);
  ScanView bad{0.0, 0.0, 0.02, 5.6, ranges};
  auto r = ExtractLayer1(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("angle_increment"), std::string::npos);
  Layer1Options o;
  o.fragment_length = -1;
  ScanView good{0.0, 0.01, 0.02, 5.6, ranges};
  auto r2 = ExtractLayer1(good, o);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.status().message().find("layer1.fragment_length"),
            std::string::npos);
}

}  // namespace
}  // namespace roomcat::laser
