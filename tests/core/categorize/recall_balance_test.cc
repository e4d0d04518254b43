#include "core/categorize/recall_balance.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace roomcat::categorize
