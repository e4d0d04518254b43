#include "core/eval/metrics.h"

#include <gtest/gtest.h>

#include <tuple>

#include "core/eval/plots.h"
#include "core/eval/report.h"

namespace roomcat::eval {
namespace {

// Paper Table 3 (MCABE) as room counts: 21 LR, 6 CO, 35 BA, 21 KI, 28 BE, 12
// WC.
ConfusionMatrix PaperMcabe() {
  ConfusionMatrix m(6);
  const int rows[6][6] = {{11, 5, 0, 3, 2, 0},  {0, 5, 1, 0, 0, 0},
                          {0, 2, 11, 3, 6, 13}, {0, 4, 1, 9, 5, 2},
                          {2, 4, 1, 2, 19, 0},  {0, 0, 1, 0, 0, 11}};
  for (int t = 0; t < 6; ++t) {
    for (int p = 0; p < 6; ++p) {
      for (int n = 0; n < rows[t][p]; ++n) EXPECT_TRUE(m.Add(t, p).ok());
    }
  }
  return m;
}

TEST(MetricsTest, ReproducesThePapersMeasuresForTable3Mcabe) {
  const ConfusionMatrix m = PaperMcabe();
  EXPECT_NEAR(m.Percent(0, 0), 52.38, 0.005);
  EXPECT_NEAR(m.Percent(2, 5), 37.14, 0.005);
  auto ms = ComputeMeasures(m);
  ASSERT_TRUE(ms.ok()) << ms.status().ToString();
  // Paper Table 2, row 225: Msr 61.59, Acc 53.66, Std 23.50.
  EXPECT_NEAR(ms->msr, 61.59, 0.005);
  EXPECT_NEAR(ms->acc, 53.66, 0.005);
  EXPECT_NEAR(ms->std, 23.50, 0.005);
  EXPECT_EQ(ms->rows, 6);
}

TEST(MetricsTest, LeavesEmptyRowsOutAndCountsNoAnswerAsWrong) {
  ConfusionMatrix m(3);
  ASSERT_TRUE(m.Add(0, 0).ok());
  ASSERT_TRUE(m.Add(0, -1).ok());  // no answer
  ASSERT_TRUE(m.Add(1, 1).ok());
  // category 2 has no test room
  auto ms = ComputeMeasures(m);
  ASSERT_TRUE(ms.ok());
  EXPECT_EQ(ms->rows, 2);
  EXPECT_DOUBLE_EQ(ms->msr, 75.0);                // (50 + 100) / 2
  EXPECT_NEAR(ms->acc, 200.0 / 3.0, 1e-12);       // 2 of 3 correct
  EXPECT_NEAR(ms->std, std::sqrt(1250.0), 1e-9);  // sample std of {50, 100}
  EXPECT_DOUBLE_EQ(m.NoAnswerPercent(0), 50.0);
  EXPECT_TRUE(m.has_no_answers());
}

TEST(MetricsTest, PerfectBalancedResultHasZeroStd) {
  ConfusionMatrix m(4);
  for (int c = 0; c < 4; ++c) ASSERT_TRUE(m.Add(c, c).ok());
  auto ms = ComputeMeasures(m);
  ASSERT_TRUE(ms.ok());
  EXPECT_DOUBLE_EQ(ms->msr, 100.0);
  EXPECT_DOUBLE_EQ(ms->acc, 100.0);
  EXPECT_DOUBLE_EQ(ms->std, 0.0);
}

TEST(MetricsTest, RejectsCategoriesOutOfRangeAndEmptyMatrices) {
  ConfusionMatrix m(2);
  EXPECT_FALSE(m.Add(2, 0).ok());
  EXPECT_FALSE(m.Add(0, 2).ok());
  EXPECT_FALSE(m.Add(-1, 0).ok());
  EXPECT_FALSE(ComputeMeasures(m).ok());
}

TEST(MetricsTest, MarkdownAndSvgShowTheRowPercentages) {
  const ConfusionMatrix m = PaperMcabe();
  const std::string md = ConfusionMarkdown(m, CategorySet::Default());
  EXPECT_NE(md.find("| LR | **52.38** | 23.81 |"), std::string::npos) << md;
  const std::string svg = ConfusionSvg(m, CategorySet::Default(), "t");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find(">91.7<"), std::string::npos);
  EXPECT_NE(svg.find("Std 23.50"), std::string::npos);
}

TEST(MetricsTest, TheBootstrapIntervalHoldsThePointAndIsDeterministic) {
  const ConfusionMatrix m = PaperMcabe();
  auto point = ComputeMeasures(m);
  auto a = BootstrapMeasures(m, 500, 7);
  auto b = BootstrapMeasures(m, 500, 7);
  ASSERT_TRUE(point.ok() && a.ok() && b.ok());
  for (auto [lo, hi, x] : {std::tuple{a->lo.msr, a->hi.msr, point->msr},
                           std::tuple{a->lo.acc, a->hi.acc, point->acc},
                           std::tuple{a->lo.std, a->hi.std, point->std}}) {
    EXPECT_LT(lo, x);
    EXPECT_GT(hi, x);
  }
  // The paper's 123 rooms: Msr is known to a few points, not to 0.01.
  EXPECT_GT(a->hi.msr - a->lo.msr, 5.0);
  EXPECT_LT(a->hi.msr - a->lo.msr, 30.0);
  EXPECT_EQ(a->lo.msr, b->lo.msr);
  EXPECT_EQ(a->hi.std, b->hi.std);
  auto other = BootstrapMeasures(m, 500, 8);
  ASSERT_TRUE(other.ok());
  EXPECT_TRUE(other->lo.msr != a->lo.msr || other->hi.std != a->hi.std) << "the seed is used";
  EXPECT_NE(IntervalLine(*a).find("95 % interval (500 bootstrap resamples"), std::string::npos)
      << IntervalLine(*a);
}

TEST(MetricsTest, ABootstrapOfAPerfectAnswerHasNoSpread) {
  ConfusionMatrix m(3);
  for (int t = 0; t < 3; ++t)
    for (int n = 0; n < 4; ++n) ASSERT_TRUE(m.Add(t, t).ok());
  // Category 2's rooms gave no answer: that row stays at 0 in every resample.
  ConfusionMatrix none(3);
  for (int t = 0; t < 2; ++t) ASSERT_TRUE(none.Add(t, t).ok());
  ASSERT_TRUE(none.Add(2, -1).ok());
  auto perfect = BootstrapMeasures(m, 200);
  auto missing = BootstrapMeasures(none, 200);
  ASSERT_TRUE(perfect.ok() && missing.ok());
  EXPECT_EQ(perfect->lo.msr, 100.0);
  EXPECT_EQ(perfect->hi.std, 0.0);
  EXPECT_NEAR(missing->lo.msr, 200.0 / 3, 1e-9);
  EXPECT_NEAR(missing->hi.msr, 200.0 / 3, 1e-9);
}

TEST(MetricsTest, BootstrapArgumentsAreChecked) {
  const ConfusionMatrix m = PaperMcabe();
  auto zero = BootstrapMeasures(m, 0);
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.status().message().find("≥ 1 resample"), std::string::npos);
  auto level = BootstrapMeasures(m, 10, 1, 1.0);
  ASSERT_FALSE(level.ok());
  EXPECT_NE(level.status().message().find("level"), std::string::npos);
  auto empty = BootstrapMeasures(ConfusionMatrix(6), 10);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("no sample"), std::string::npos);
}

}  // namespace
}  // namespace roomcat::eval
