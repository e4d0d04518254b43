#include "core/categorize/distribution.h"

#include <numeric>
#include <random>

#include <gtest/gtest.h>

namespace roomcat::categorize {
namespace {

double Sum(const Distribution& d) { return std::accumulate(d.p.begin(), d.p.end(), 0.0); }

Distribution Of(std::vector<double> p) { return {std::move(p), true}; }

TEST(LaserVoteTest, NormalizesMeanAffinityPerCategory) {
  // Eq. (8): μ = (0.6, 0.2, 0.0) → P = (0.75, 0.25, 0).
  auto d = LaserPartDistribution({{0.5, 0.7}, {0.2}, {}});
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d->p[0], 0.75, 1e-12);
  EXPECT_NEAR(d->p[1], 0.25, 1e-12);
  EXPECT_EQ(d->p[2], 0.0);
  EXPECT_EQ(d->Map(), 0);
}

TEST(LaserVoteTest, TheBestVoteTakesEachCategorysLargestAffinity) {
  // Category 0's exemplars are unlike one another (0.1, 0.1, 0.9: mean 0.367),
  // category 1's alike (0.5, 0.5: mean 0.5). The mean vote picks 1, the best
  // vote μ = (0.9, 0.5) → P = (0.643, 0.357) picks 0.
  const std::vector<std::vector<double>> psi = {{0.1, 0.1, 0.9}, {0.5, 0.5}, {}};
  auto mean = LaserPartDistribution(psi, LaserVote::kMean);
  auto best = LaserPartDistribution(psi, LaserVote::kBest);
  ASSERT_TRUE(mean.ok() && best.ok());
  EXPECT_EQ(mean->Map(), 1);
  EXPECT_EQ(best->Map(), 0);
  EXPECT_NEAR(best->p[0], 0.9 / 1.4, 1e-12);
  EXPECT_NEAR(best->p[1], 0.5 / 1.4, 1e-12);
  EXPECT_EQ(best->p[2], 0.0);
  EXPECT_STREQ(LaserVoteName(LaserVote::kBest), "best");
  EXPECT_STREQ(LaserVoteName(LaserVote::kMean), "mean");
  EXPECT_FALSE(LaserPartDistribution({{0.2, -1.0}}, LaserVote::kBest).ok());
  EXPECT_DOUBLE_EQ(LaserCategoryScore({0.1, 0.1, 0.9}, LaserVote::kBest), 0.9);
  EXPECT_NEAR(LaserCategoryScore({0.1, 0.1, 0.9}, LaserVote::kMean), 1.1 / 3, 1e-12);
  EXPECT_EQ(LaserCategoryScore({}, LaserVote::kBest), 0.0);
}

TEST(LaserVoteTest, AllZeroAffinitiesAreUniformNotNaN) {
  auto d = LaserPartDistribution({{0.0}, {0.0, 0.0}});
  ASSERT_TRUE(d.ok());
  EXPECT_DOUBLE_EQ(d->p[0], 0.5);
  EXPECT_DOUBLE_EQ(d->p[1], 0.5);
}

TEST(LaserVoteTest, NaNOrNegativeAffinityIsAnError) {
  EXPECT_FALSE(LaserPartDistribution({{std::nan("")}, {0.1}}).ok());
  EXPECT_FALSE(LaserPartDistribution({{-0.1}, {0.1}}).ok());
  EXPECT_FALSE(LaserPartDistribution({}).ok());
}

TEST(SoftVoteTest, SumsToOneForRandomVotes) {
  const unsigned seed = 20261213;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<Distribution> parts;
    const int n = 1 + trial % 7;
    for (int j = 0; j < n; ++j) {
      std::vector<std::vector<double>> psi(6);
      for (auto& c : psi) c = {u(rng), u(rng)};
      parts.push_back(*LaserPartDistribution(psi));
    }
    auto room = SoftVote(parts, 6);
    ASSERT_TRUE(room.ok());
    EXPECT_NEAR(Sum(*room), 1.0, 1e-12) << "seed " << seed << " trial " << trial;
  }
}

TEST(SoftVoteTest, EachPartVotesWithItsProbabilities) {
  auto room = SoftVote({Of({0.9, 0.1}), Of({0.4, 0.6}), Of({0.4, 0.6})}, 2);
  ASSERT_TRUE(room.ok());
  EXPECT_NEAR(room->p[0], 1.7 / 3, 1e-12);
  EXPECT_EQ(room->Map(), 0) << "soft votes, not a hard majority (which would say 1)";
}

TEST(SoftVoteTest, NoPartsIsUnavailable) {
  auto room = SoftVote({}, 3);
  ASSERT_TRUE(room.ok());
  EXPECT_FALSE(room->available);
  EXPECT_FALSE(SoftVote({Of({0.5, 0.5})}, 3).ok()) << "size mismatch is an error";
}

TEST(FusionTest, WeightOneIsLaserAndZeroIsVision) {
  const Distribution laser = Of({0.7, 0.2, 0.1}), vision = Of({0.1, 0.1, 0.8});
  EXPECT_EQ(Fuse(laser, vision, 1.0)->p, laser.p);
  EXPECT_EQ(Fuse(laser, vision, 0.0)->p, vision.p);
  auto mid = Fuse(laser, vision, 0.88);
  EXPECT_NEAR(mid->p[2], 0.88 * 0.1 + 0.12 * 0.8, 1e-12);
  EXPECT_NEAR(Sum(*mid), 1.0, 1e-12);
}

TEST(FusionTest, AMissingModalityGivesTheOtherFullWeight) {
  const Distribution laser = Of({0.7, 0.3});
  auto only_laser = Fuse(laser, Distribution::Unavailable(2), 0.2);
  EXPECT_EQ(only_laser->p, laser.p);
  auto only_vision = Fuse(Distribution::Unavailable(2), laser, 0.99);
  EXPECT_EQ(only_vision->p, laser.p);
  EXPECT_FALSE(Fuse(Distribution::Unavailable(2), Distribution::Unavailable(2), 0.5)->available);
  EXPECT_FALSE(Fuse(laser, laser, 1.5).ok());
}

TEST(SoftmaxTest, StableForLargeNegativeDistances) {
  // Vision affinities are negative Euclidean distances: large magnitudes
  // must not underflow to 0/0.
  auto d = Softmax({-1000.0, -1001.0, -1010.0}, 1.0);
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(Sum(*d), 1.0, 1e-12);
  EXPECT_GT(d->p[0], d->p[1]);
  EXPECT_EQ(d->Map(), 0);
  EXPECT_FALSE(Softmax({1.0}, 0.0).ok());
}

}  // namespace
}  // namespace roomcat::categorize
