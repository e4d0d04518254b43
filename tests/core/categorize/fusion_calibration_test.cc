// The fusion learned at training (docs/spec.md §10.1): the w that scores the
// training rooms best, the evaluation's tie rule, and the fused balance.

#include "core/categorize/fusion_calibration.h"

#include <gtest/gtest.h>

namespace roomcat::categorize {
namespace {

Distribution D(std::vector<double> p) { return Distribution{std::move(p), true}; }

TEST(FusionCalibrationTest, TheWeightIsTheOneThatScoresTheTrainingRoomsBest) {
  // Laser is right on rooms 0 and 1, vision on 2 and 3; each is sure where it
  // is right and only mildly wrong elsewhere, so mid weights get all four.
  const std::vector<Distribution> laser = {D({0.9, 0.1}), D({0.1, 0.9}), D({0.45, 0.55}),
                                           D({0.55, 0.45})};
  const std::vector<Distribution> vision = {D({0.45, 0.55}), D({0.55, 0.45}), D({0.9, 0.1}),
                                            D({0.1, 0.9})};
  const std::vector<CategoryId> labels = {0, 1, 0, 1};
  auto w = ChooseFusionWeight(laser, vision, labels, 2);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_NEAR(*w, 0.5, 1e-9) << "every w in the winning band ties; the middle one is kept";
  auto all = [&](double x) {
    int right = 0;
    for (std::size_t r = 0; r < labels.size(); ++r) {
      right += Fuse(laser[r], vision[r], x)->Map() == labels[r];
    }
    return right;
  };
  EXPECT_EQ(all(*w), 4);
  EXPECT_LT(all(1.0), 4) << "laser alone misses rooms";
  EXPECT_LT(all(0.0), 4) << "vision alone misses rooms";

  // Vision right everywhere and laser sure and wrong: w below 0.5 (0.47,
  // the w nearest 0.5 of those that keep both rooms right).
  auto v = ChooseFusionWeight({D({0.05, 0.95}), D({0.95, 0.05})}, {D({0.9, 0.1}), D({0.1, 0.9})},
                              {0, 1}, 2);
  ASSERT_TRUE(v.ok());
  EXPECT_NEAR(*v, 0.47, 1e-9);
  auto s = ScoreAnswers({D({0.9, 0.1}), Distribution::Unavailable(2)}, {0, 1}, 2);
  ASSERT_TRUE(s.ok());
  EXPECT_DOUBLE_EQ(s->msr, 50) << "an unavailable answer is wrong";
}

TEST(FusionCalibrationTest, FixedWeightsNeedEveryCategoryForABalance) {
  const std::vector<Distribution> l = {D({0.6, 0.4}), D({0.7, 0.3}), D({0.55, 0.45})};
  const std::vector<Distribution> v = {D({0.6, 0.4}), D({0.6, 0.4}), D({0.6, 0.4})};
  auto f = FitFusionCalibration(l, v, {0, 1, 1}, 2, 0.3, 0.88);
  ASSERT_TRUE(f.ok()) << f.status().ToString();
  EXPECT_DOUBLE_EQ(f->laser_weight, 0.3);
  EXPECT_FALSE(f->weight_fitted);
  ASSERT_EQ(f->fused_balance.size(), 2u);
  EXPECT_GT(f->fused_balance[1], f->fused_balance[0])
      << "every room says category 0: the balance lifts category 1";
  // Category 1 has no room with both answers: no balance, the default w.
  auto none = FitFusionCalibration(l, {D({0.6, 0.4}), Distribution::Unavailable(2),
                                       Distribution::Unavailable(2)},
                                   {0, 1, 1}, 2, std::nullopt, 0.88);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->fused_balance.empty());
  EXPECT_DOUBLE_EQ(none->laser_weight, 0.88);
  EXPECT_FALSE(none->weight_fitted);
  EXPECT_FALSE(FitFusionCalibration(l, v, {0, 1}, 2, std::nullopt, 0.88).ok())
      << "sizes must agree";
}

}  // namespace
}  // namespace roomcat::categorize
