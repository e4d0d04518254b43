#include "core/categorize/recall_balance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace roomcat::categorize {
namespace {

double Sum(const Distribution& d) {
  double s = 0;
  for (double p : d.p) s += p;
  return s;
}

TEST(RecallBalanceTest, WeightsTheCategoryAVoteFavoursDownUntilRecallsAreEqual) {
  // Category 0 wins every room: its rooms at (0.9, 0.1), category 1's at
  // (0.6, 0.4). Any log-weight gap in (log 1.5, log 9) separates them; the
  // smallest on the grid is 0.5, taken on the first coordinate tried.
  std::vector<Distribution> rooms;
  std::vector<CategoryId> labels;
  for (int i = 0; i < 3; ++i) {
    rooms.push_back({{0.9, 0.1}, true});
    labels.push_back(0);
    rooms.push_back({{0.6, 0.4}, true});
    labels.push_back(1);
  }
  rooms.push_back(Distribution::Unavailable(2));  // skipped, not counted
  labels.push_back(1);
  auto w = FitRecallBalance(rooms, labels, 2);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  ASSERT_EQ(w->size(), 2u);
  EXPECT_NEAR(std::log((*w)[1] / (*w)[0]), 0.5, 1e-9);
  for (size_t r = 0; r + 1 < rooms.size(); ++r) {
    auto b = ApplyRecallBalance(rooms[r], *w);
    ASSERT_TRUE(b.ok());
    EXPECT_EQ(b->Map(), labels[r]) << r;
    EXPECT_NEAR(Sum(*b), 1.0, 1e-12);
  }
  EXPECT_FALSE(ApplyRecallBalance(rooms.back(), *w)->available);
  EXPECT_FALSE(ApplyRecallBalance(rooms[0], {1.0}).ok());  // 1 weight, 2 categories
  EXPECT_FALSE(FitRecallBalance({}, {}, 0).ok());

  // Already balanced: nothing to gain, so every weight stays 1.
  auto same = FitRecallBalance({{{0.9, 0.1}, true}, {{0.2, 0.8}, true}}, {0, 1}, 2);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(*same, (std::vector<double>{1.0, 1.0}));

  EXPECT_FALSE(FitRecallBalance({{{0.5, 0.5}, true}}, {0, 1}, 2).ok());
  EXPECT_FALSE(FitRecallBalance({{{0.5, 0.5}, true}}, {2}, 2).ok());
  EXPECT_FALSE(FitRecallBalance({{{0.2, 0.3, 0.5}, true}}, {0}, 2).ok());
}


// Per-category recalls (%) of the MAP of each room after the weights w.
std::vector<double> Recalls(const std::vector<Distribution>& rooms,
                            const std::vector<CategoryId>& labels, const std::vector<double>& w,
                            int k) {
  std::vector<int> hit(k, 0), n(k, 0);
  for (size_t r = 0; r < rooms.size(); ++r) {
    ++n[labels[r]];
    if (ApplyRecallBalance(rooms[r], w)->Map() == labels[r]) ++hit[labels[r]];
  }
  std::vector<double> out;
  for (int c = 0; c < k; ++c) out.push_back(100.0 * hit[c] / n[c]);
  return out;
}

// A room over two categories with log(p_1 / p_0) = l.
Distribution WithLogRatio(double l) {
  const double p1 = 1.0 / (1.0 + std::exp(-l));
  return {{1.0 - p1, p1}, true};
}

TEST(RecallBalanceTest, AStdPenaltyPrefersEvenRecallsToAHigherMeanBoughtWithOneCategory) {
  // Five rooms of category 0 and twenty of category 1; the balance moves the
  // threshold T on l = log(p_1 / p_0) (category 1 iff l > T). For T in
  // [-6.05, -2.55) the recalls are 80 / 75 (Msr 77.5, Std 3.5); for T in
  // [-2.05, -1.05) they are 100 / 60 (Msr 80, Std 28.3). The values sit
  // between grid points, so no room is tied.
  std::vector<Distribution> rooms;
  std::vector<CategoryId> labels;
  auto add = [&](CategoryId c, double l, int times) {
    for (int i = 0; i < times; ++i) {
      rooms.push_back(WithLogRatio(l));
      labels.push_back(c);
    }
  };
  add(0, -6.05, 4);
  add(0, -2.05, 1);
  add(1, -1.05, 12);
  add(1, -2.55, 3);
  add(1, -8.05, 5);

  auto plain = FitRecallBalance(rooms, labels, 2);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_EQ(Recalls(rooms, labels, *plain, 2), (std::vector<double>{100.0, 60.0}));
  auto same = FitRecallBalance(rooms, labels, 2, 0.0);  // λ = 0 is the plain fit
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(*same, *plain);

  // λ = 0.5: 80 − 0.5·28.3 = 65.9 < 77.5 − 0.5·3.5 = 75.7.
  auto even = FitRecallBalance(rooms, labels, 2, 0.5);
  ASSERT_TRUE(even.ok()) << even.status().ToString();
  EXPECT_EQ(Recalls(rooms, labels, *even, 2), (std::vector<double>{80.0, 75.0}));
  // The smallest |b| on the plateau: b_0 = -2.6 on the first coordinate.
  EXPECT_NEAR(std::log((*even)[1] / (*even)[0]), 2.6, 1e-9);
  // λ = 0.05: 80 − 1.41 = 78.6 > 77.5 − 0.18 = 77.3, so still the plain fit.
  auto small = FitRecallBalance(rooms, labels, 2, 0.05);
  ASSERT_TRUE(small.ok());
  EXPECT_EQ(Recalls(rooms, labels, *small, 2), (std::vector<double>{100.0, 60.0}));

  for (double bad : {-0.1, std::nan(""), std::numeric_limits<double>::infinity()}) {
    auto r = FitRecallBalance(rooms, labels, 2, bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("Std penalty"), std::string::npos)
        << r.status().ToString();
  }
}

}  // namespace
}  // namespace roomcat::categorize
