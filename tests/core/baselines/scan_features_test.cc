#include "core/baselines/scan_features.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace roomcat::baselines {
namespace {

constexpr double kFov = 4.1887902;  // 240°
constexpr int kBeams = 682;

struct HandScan {
  std::vector<float> ranges;
  laser::ScanView view() const {
    return {-kFov / 2, kFov / (kBeams - 1), 0.02, 5.6, ranges};
  }
};

HandScan Circle(double r) {
  return {std::vector<float>(kBeams, static_cast<float>(r))};
}

double Feature(const std::vector<float>& f, const std::string& name) {
  const auto names = ScanFeatureNames(ScanFeatureOptions{});
  const auto it = std::find(names.begin(), names.end(), name);
  EXPECT_NE(it, names.end()) << name;
  return f.at(it - names.begin());
}

TEST(ScanFeaturesTest, CircleGivesItsRadiusAndNoSpread) {
  const HandScan scan = Circle(2.5);
  auto f = ExtractScanFeatures(scan.view(), {});
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  ASSERT_EQ(f->size(), ScanFeatureNames({}).size());
  EXPECT_NEAR(Feature(*f, "range_mean"), 2.5, 1e-6);
  EXPECT_NEAR(Feature(*f, "range_std"), 0.0, 1e-6);
  EXPECT_NEAR(Feature(*f, "diff_mean"), 0.0, 1e-6);
  EXPECT_EQ(Feature(*f, "gaps>0.25"), 0);
  EXPECT_NEAR(Feature(*f, "no_return_fraction"), 0.0, 1e-12);
  // A 240° sector closed through the sensor: area θ/2 · r².
  EXPECT_NEAR(Feature(*f, "area"), kFov / 2 * 2.5 * 2.5,
              0.01 * kFov / 2 * 2.5 * 2.5);
  EXPECT_NEAR(Feature(*f, "perimeter"), kFov * 2.5 + 2 * 2.5, 0.05);
}

TEST(ScanFeaturesTest, BiggerCircleHasBiggerAreaSameShape) {
  auto small = ExtractScanFeatures(Circle(1.0).view(), {});
  auto big = ExtractScanFeatures(Circle(3.0).view(), {});
  ASSERT_TRUE(small.ok() && big.ok());
  EXPECT_NEAR(Feature(*big, "area") / Feature(*small, "area"), 9.0, 0.01);
  // Compactness and Hu invariants do not depend on scale.
  EXPECT_NEAR(Feature(*big, "compactness"), Feature(*small, "compactness"),
              1e-4);
  EXPECT_NEAR(Feature(*big, "hu1"), Feature(*small, "hu1"), 1e-4);
}

TEST(ScanFeaturesTest, CountsAStepAsOneGapAtEachSmallerThreshold) {
  HandScan scan{std::vector<float>(kBeams, 1.0f)};
  for (int i = kBeams / 2; i < kBeams; ++i)
    scan.ranges[i] = 2.5f;  // a 1.5 m step
  auto f = ExtractScanFeatures(scan.view(), {});
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(Feature(*f, "gaps>0.25"), 1);
  EXPECT_EQ(Feature(*f, "gaps>1"), 1);
  EXPECT_EQ(Feature(*f, "gaps>2"), 0);
  EXPECT_EQ(Feature(*f, "relative_gaps"), 1);  // 1 / 2.5 < 0.6
  EXPECT_NEAR(Feature(*f, "range_mean"), 1.75, 1e-3);
}

TEST(ScanFeaturesTest, InterpolatesDropoutsAndTreatsLongRunsAsOpenSpace) {
  HandScan scan = Circle(2.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  scan.ranges[100] = nan;                                     // single dropout
  scan.ranges[200] = scan.ranges[201] = 0.0f;                 // below range_min
  for (int i = 400; i < 450; ++i) scan.ranges[i] = INFINITY;  // a doorway: open
  const auto r = EffectiveRanges(scan.view(), {});
  ASSERT_EQ(r.size(), static_cast<std::size_t>(kBeams));
  EXPECT_NEAR(r[100], 2.0, 1e-6);
  EXPECT_NEAR(r[200], 2.0, 1e-6);
  EXPECT_NEAR(r[201], 2.0, 1e-6);
  EXPECT_DOUBLE_EQ(r[420], 5.6);
  auto f = ExtractScanFeatures(scan.view(), {});
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR(Feature(*f, "no_return_fraction"), 53.0 / kBeams, 1e-9);
  for (float v : *f) EXPECT_TRUE(std::isfinite(v));
}

TEST(ScanFeaturesTest, ScanWithTooFewReturnsGivesNoFeatures) {
  HandScan scan{std::vector<float>(kBeams, INFINITY)};
  auto f = ExtractScanFeatures(scan.view(), {});
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->empty());
  for (int i = 0; i < 20; ++i) scan.ranges[i] = 1.0f;  // 3 % < 5 %
  f = ExtractScanFeatures(scan.view(), {});
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->empty());
}

TEST(ScanFeaturesTest, RejectsMalformedViewAndBadOptions) {
  HandScan scan = Circle(1.0);
  laser::ScanView v = scan.view();
  v.angle_increment = 0.0;
  EXPECT_EQ(ExtractScanFeatures(v, {}).status().code(),
            StatusCode::kInvalidArgument);
  ScanFeatureOptions o;
  o.gap_thresholds = {0.5, -1.0};
  EXPECT_EQ(o.Validate().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(o.Validate().message().find("gap_thresholds"), std::string::npos);
}

}  // namespace
}  // namespace roomcat::baselines
