#include "core/sim/laser_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace roomcat::sim {
namespace {

RayCaster Square(double side) {
  std::vector<Segment> s = {{{0, 0}, {side, 0}},
                            {{side, 0}, {side, side}},
                            {{side, side}, {0, side}},
                            {{0, side}, {0, 0}}};
  return *RayCaster::Create(s);
}

TEST(LaserModelTest, ScanHasUrgGeometry) {
  std::mt19937_64 rng(1);
  const LaserModelOptions o;
  const auto s = SimulateScan(Square(4), {2, 2, 0}, 3.0, o, &rng);
  EXPECT_EQ(s.size(), 682);
  EXPECT_NEAR((s.angle_max - s.angle_min) * 180 / 3.14159265358979, 239.4, 0.1);
  EXPECT_NEAR(s.angle_increment * 180 / 3.14159265358979, 0.3516, 1e-4);
  EXPECT_FLOAT_EQ(s.range_min, 0.02f);
  EXPECT_FLOAT_EQ(s.range_max, 5.6f);
  EXPECT_DOUBLE_EQ(s.stamp, 3.0);
  EXPECT_TRUE(sensor::ValidateLaserScan(s).ok());
  // The middle beam looks along +x at the wall 2 m away.
  EXPECT_NEAR(s.ranges[341], 2.0, 0.1);
}

TEST(LaserModelTest, NoiseAndDropoutsFollowTheModel) {
  const uint64_t seed = 7;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const LaserModelOptions o;
  const RayCaster room = Square(6);
  int beams = 0, dropouts = 0;
  double sq_near = 0, sq_far = 0;
  int n_near = 0, n_far = 0;
  for (int k = 0; k < 200; ++k) {
    // At x = 0.5 the wall behind is 0.5 m away; at x = 3 the walls are 3 m
    // away.
    const bool near = k % 2 == 0;
    const sensor::Pose2D pose{near ? 5.5 : 3.0, 3.0, 0.0};
    const auto s = SimulateScan(room, pose, 0, o, &rng);
    const int mid = 341;
    for (int i = mid - 5; i <= mid + 5; ++i) {
      const float r = s.ranges[static_cast<size_t>(i)];
      const double truth = (6.0 - pose.x) / std::cos(s.BeamAngle(i));
      if (std::isnan(r)) continue;
      (near ? sq_near : sq_far) += (r - truth) * (r - truth);
      ++(near ? n_near : n_far);
    }
    for (float r : s.ranges) {
      ++beams;
      dropouts += std::isnan(r);
    }
  }
  const double rate = static_cast<double>(dropouts) / beams;
  EXPECT_NEAR(rate, 0.01, 0.003) << "1 % random dropouts";
  EXPECT_NEAR(std::sqrt(sq_near / n_near), 0.01, 0.003) << "σ = 1 cm below 1 m";
  EXPECT_NEAR(std::sqrt(sq_far / n_far), 0.03, 0.008) << "σ = 1 % of 3 m";
}

TEST(LaserModelTest, NothingInRangeIsNoReturn) {
  std::mt19937_64 rng(3);
  const auto s =
      SimulateScan(Square(20), {10, 10, 0}, 0, LaserModelOptions{}, &rng);
  EXPECT_TRUE(sensor::ValidPoints(s).empty()) << "walls 10 m away exceed 5.6 m";
}

TEST(LaserModelTest, SameSeedSameScan) {
  std::mt19937_64 a(5), b(5);
  const RayCaster room = Square(4);
  const auto s1 = SimulateScan(room, {1, 1, 0.3}, 0, LaserModelOptions{}, &a);
  const auto s2 = SimulateScan(room, {1, 1, 0.3}, 0, LaserModelOptions{}, &b);
  ASSERT_EQ(s1.size(), s2.size());
  for (int i = 0; i < s1.size(); ++i) {
    const float x = s1.ranges[static_cast<size_t>(i)],
                y = s2.ranges[static_cast<size_t>(i)];
    ASSERT_TRUE((std::isnan(x) && std::isnan(y)) || x == y) << i;
  }
}

}  // namespace
}  // namespace roomcat::sim

namespace roomcat::sim {
namespace {

// core/sim/DATASET.md "Sensors": the named models' geometry.
TEST(LaserModelTest, NamedModelsHaveTheirGeometry) {
  struct Want {
    const char* name;
    int beams;
    double step_deg, fov_deg, range_min, range_max;
  };
  for (const Want& w : {Want{"urg-04lx", 682, 0.3516, 239.4, 0.02, 5.6},
                        Want{"lidar-360", 360, 1.0, 359.0, 0.15, 12.0},
                        Want{"scanner-270", 811, 1.0 / 3.0, 270.0, 0.05, 25.0}}) {
    SCOPED_TRACE(w.name);
    auto o = NamedLaserModel(w.name);
    ASSERT_TRUE(o.ok()) << o.status().ToString();
    EXPECT_EQ(o->model, w.name);
    ASSERT_TRUE(o->Validate().ok());
    std::mt19937_64 rng(3);
    const auto s = SimulateScan(Square(8), {4, 4, 0.3}, 1.0, *o, &rng);
    EXPECT_EQ(s.size(), w.beams);
    EXPECT_NEAR(s.angle_increment * 180 / 3.14159265358979, w.step_deg, 1e-4);
    EXPECT_NEAR((s.angle_max - s.angle_min) * 180 / 3.14159265358979, w.fov_deg, 0.1);
    EXPECT_FLOAT_EQ(s.range_min, static_cast<float>(w.range_min));
    EXPECT_FLOAT_EQ(s.range_max, static_cast<float>(w.range_max));
    EXPECT_TRUE(sensor::ValidateLaserScan(s).ok());
  }
  // The default options are the URG-04LX.
  EXPECT_EQ(NamedLaserModel("urg-04lx")->beams, LaserModelOptions().beams);
  auto bad = NamedLaserModel("sick-lms");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("lidar-360"), std::string::npos);
}

TEST(LaserModelTest, DarkSegmentsLoseMostOfTheirBeamsAndOnlyThem) {
  const RayCaster room = Square(4);
  std::vector<std::uint8_t> dark = {1, 0, 0, 0};  // the wall along y = 0
  LaserModelOptions o;
  o.dropout_probability = 0;
  int on_dark = 0, lost_dark = 0, other = 0, lost_other = 0;
  std::mt19937_64 rng(11);
  for (int k = 0; k < 50; ++k) {
    // Facing -y: the dark wall is ahead, the side walls left and right.
    const auto s = SimulateScan(room, {2, 2, -1.5707963}, 0, o, &rng, &dark);
    for (int i = 0; i < s.size(); ++i) {
      const double a = -1.5707963 + s.angle_min + i * s.angle_increment;
      const bool ahead = std::abs(std::cos(a)) < 0.6 && std::sin(a) < 0;
      const bool lost = !std::isfinite(s.ranges[static_cast<size_t>(i)]);
      if (ahead) {
        ++on_dark;
        lost_dark += lost;
      } else if (std::abs(std::cos(a)) > 0.8) {
        ++other;
        lost_other += lost;
      }
    }
  }
  EXPECT_NEAR(static_cast<double>(lost_dark) / on_dark, 0.9, 0.03);
  EXPECT_EQ(lost_other, 0);
  // Without `dark` the same stream gives the clean scan's no-returns only.
  std::mt19937_64 a(5), b(5);
  const std::vector<std::uint8_t> none(4, 0);
  const auto s1 = SimulateScan(room, {2, 2, 0}, 0, LaserModelOptions(), &a);
  const auto s2 = SimulateScan(room, {2, 2, 0}, 0, LaserModelOptions(), &b, &none);
  for (int i = 0; i < s1.size(); ++i) {
    const float x = s1.ranges[static_cast<size_t>(i)], y = s2.ranges[static_cast<size_t>(i)];
    EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << i;
  }
}

}  // namespace
}  // namespace roomcat::sim
