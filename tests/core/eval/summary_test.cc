// Figures over several draws (core/eval/summary.h): predictions.tsv read
// back, joined per draw, and measured per draw, on average and pooled —
// checked against hand computations, and bad files refused by line.

#include "core/eval/summary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace roomcat::eval {
namespace {

// Two categories A, B; runs x and y; four rooms per draw.
constexpr char kDraw1[] =
    "room\tflat_group\ttruth\tx_map\tx_A\tx_B\ty_map\ty_A\ty_B\n"
    "a1\t0\tA\tA\t0.9\t0.1\tA\t0.6\t0.4\n"
    "a2\t1\tA\tB\t0.2\t0.8\tA\t0.7\t0.3\n"
    "b1\t2\tB\tB\t0.1\t0.9\tA\t0.5\t0.5\n"
    "b2\t3\tB\tB\t0.3\t0.7\tB\t0.4\t0.6\n";
// x answers A A A and nothing for b2 ("-": no answer, counted wrong).
constexpr char kDraw2[] =
    "room\tflat_group\ttruth\tx_map\tx_A\tx_B\ty_map\ty_A\ty_B\n"
    "a1\t0\tA\tA\t0.9\t0.1\tA\t0.6\t0.4\n"
    "a2\t1\tA\tA\t0.8\t0.2\tB\t0.3\t0.7\n"
    "b1\t2\tB\tA\t0.6\t0.4\tB\t0.2\t0.8\n"
    "b2\t3\tB\t-\t-\t-\tB\t0.4\t0.6\n";

PredictionsTable Parse(const char* text) {
  auto t = ParsePredictions(text, "test.tsv");
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  return t.ok() ? *t : PredictionsTable{};
}

TEST(SummaryTest, ParsesRunsCategoriesAndMissingAnswers) {
  const PredictionsTable t = Parse(kDraw2);
  EXPECT_EQ(t.abbrevs, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(t.runs, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(t.rooms, (std::vector<std::string>{"a1", "a2", "b1", "b2"}));
  EXPECT_EQ(t.truth, (std::vector<CategoryId>{0, 0, 1, 1}));
  EXPECT_EQ(t.answers[0], (std::vector<CategoryId>{0, 0, 0, -1}));
  EXPECT_EQ(t.answers[1], (std::vector<CategoryId>{0, 1, 1, 1}));
}

TEST(SummaryTest, MeasuresPerDrawTheirSpreadAndThePooledMatrix) {
  auto s = SummarizeDraws({{"d1", Parse(kDraw1)}, {"d2", Parse(kDraw2)}});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->runs.size(), 2u);
  const RunSummary& x = s->runs[0];
  EXPECT_EQ(x.run, "x");
  // d1: A 1/2, B 2/2 → Msr 75, Acc 75, Std sd(50, 100) = 35.36.
  EXPECT_NEAR(x.per_draw[0].msr, 75, 1e-9);
  EXPECT_NEAR(x.per_draw[0].acc, 75, 1e-9);
  EXPECT_NEAR(x.per_draw[0].std, 50 / std::sqrt(2.0), 1e-9);
  // d2: A 2/2, B 0/2 (one wrong, one unanswered) → Msr 50, Std 70.71.
  EXPECT_NEAR(x.per_draw[1].msr, 50, 1e-9);
  EXPECT_NEAR(x.per_draw[1].std, 100 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(x.msr.mean, 62.5, 1e-9);
  EXPECT_NEAR(x.msr.sd, 25 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(x.msr.min, 50, 1e-9);
  EXPECT_NEAR(x.msr.max, 75, 1e-9);
  // Pooled: A 3/4, B 2/4 → Msr 62.5, Acc 5/8.
  EXPECT_EQ(x.pooled.count(1, 0), 1);
  EXPECT_EQ(x.pooled.no_answer(1), 1);
  EXPECT_NEAR(x.pooled_measures.msr, 62.5, 1e-9);
  EXPECT_NEAR(x.pooled_measures.acc, 62.5, 1e-9);
  // y: d1 A 2/2, B 1/2 → 75; d2 A 1/2, B 2/2 → 75: no spread.
  EXPECT_NEAR(s->runs[1].msr.mean, 75, 1e-9);
  EXPECT_NEAR(s->runs[1].msr.sd, 0, 1e-9);
  auto paired = PairedDifferences(*s, "x");
  ASSERT_TRUE(paired.ok());
  ASSERT_EQ(paired->size(), 1u);
  // y − x: Msr 0 then +25; Std 0 then 35.36 − 70.71.
  EXPECT_NEAR((*paired)[0].msr.mean, 12.5, 1e-9);
  EXPECT_NEAR((*paired)[0].msr.sd, 25 / std::sqrt(2.0), 1e-9);
  EXPECT_EQ((*paired)[0].higher_msr, 1);  // a tie is not higher
  EXPECT_NEAR((*paired)[0].std.mean, -25 / std::sqrt(2.0), 1e-9);
  EXPECT_EQ((*paired)[0].lower_std, 1);
  auto unknown = PairedDifferences(*s, "z");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("'z' to compare against (known: x, y)"),
            std::string::npos)
      << unknown.status().ToString();
  auto rendered = DrawsSummaryMarkdown(*s);
  ASSERT_TRUE(rendered.ok());
  const std::string& md = *rendered;
  EXPECT_NE(md.find("| y | +12.50 ± 17.68 | 1 of 2 | -17.68 ± 25.00 | 1 of 2 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| x | 62.50 ± 17.68 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| x | 75.00 / 35.36 | 50.00 / 70.71 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 62.50 / 62.50 / 17.68 |"), std::string::npos) << md;
}

TEST(SummaryTest, JoinMatchesRoomsByNameAndPrefixesRuns) {
  // The second report lists the rooms in another order.
  const PredictionsTable b = Parse(
      "room\tflat_group\ttruth\tz_map\tz_A\tz_B\n"
      "b2\t3\tB\tA\t0.6\t0.4\n"
      "a1\t0\tA\tA\t0.9\t0.1\n"
      "b1\t2\tB\tB\t0.1\t0.9\n"
      "a2\t1\tA\tB\t0.1\t0.9\n");
  auto j = JoinReports({{"one", Parse(kDraw1)}, {"two", b}});
  ASSERT_TRUE(j.ok()) << j.status().ToString();
  EXPECT_EQ(j->runs, (std::vector<std::string>{"one/x", "one/y", "two/z"}));
  EXPECT_EQ(j->answers[2], (std::vector<CategoryId>{0, 1, 1, 0}));  // a1 a2 b1 b2
}

TEST(SummaryTest, JoinRefusesReportsOfAnotherDraw) {
  const PredictionsTable other_truth = Parse(
      "room\tflat_group\ttruth\tz_map\tz_A\tz_B\n"
      "a1\t0\tA\tA\t1\t0\n"
      "a2\t1\tB\tA\t1\t0\n"
      "b1\t2\tB\tA\t1\t0\n"
      "b2\t3\tB\tA\t1\t0\n");
  auto j = JoinReports({{"one", Parse(kDraw1)}, {"two", other_truth}});
  ASSERT_FALSE(j.ok());
  EXPECT_NE(j.status().message().find("room 'a2' is B in 'two' but A in 'one'"),
            std::string::npos)
      << j.status().ToString();
  const PredictionsTable other_room = Parse(
      "room\tflat_group\ttruth\tz_map\tz_A\tz_B\n"
      "a1\t0\tA\tA\t1\t0\n"
      "a9\t1\tA\tA\t1\t0\n"
      "b1\t2\tB\tA\t1\t0\n"
      "b2\t3\tB\tA\t1\t0\n");
  j = JoinReports({{"one", Parse(kDraw1)}, {"two", other_room}});
  ASSERT_FALSE(j.ok());
  EXPECT_NE(j.status().message().find("room 'a9' of report 'two'"), std::string::npos);
}

TEST(SummaryTest, ARunMissingFromADrawIsAnErrorNamingBoth) {
  const PredictionsTable only_x = Parse(
      "room\tflat_group\ttruth\tx_map\tx_A\tx_B\n"
      "a1\t0\tA\tA\t1\t0\n");
  auto s = SummarizeDraws({{"d1", Parse(kDraw1)}, {"d2", only_x}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("run 'y' is in draw 'd1' but not in 'd2'"),
            std::string::npos)
      << s.status().ToString();
  s = SummarizeDraws({{"d2", only_x}, {"d1", Parse(kDraw1)}});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("run 'y' is in draw 'd1' but not in 'd2'"),
            std::string::npos);
}

TEST(SummaryTest, BadFilesAreRefusedNamingTheLineAndColumn) {
  const std::string head = "room\tflat_group\ttruth\tx_map\tx_A\tx_B\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "empty"},
      {"name\tgroup\n", "line 1 is not a predictions header"},
      {"room\tflat_group\ttruth\tx_A\tx_B\n", "column 4 'x_A' is not a <run>_map"},
      {"room\tflat_group\ttruth\tx_map\ty_A\n", "'y_A' does not belong to run 'x'"},
      {"room\tflat_group\ttruth\tx_map\tx_A\tx_B\ty_map\ty_A\n", "each run needs 3"},
      {"room\tflat_group\ttruth\tx_map\tx_A\tx_B\ty_map\ty_A\ty_C\n",
       "column 9 is 'y_C', expected 'y_B'"},
      {"room\tflat_group\ttruth\tx_map\tx_A\tx_A\n", "duplicate category name 'a'"},
      {head, "a header and no room"},
      {head + "a1\t0\tA\tA\t1\n", "line 2 has 5 columns, the header 6"},
      {head + "a1\t0\tK\tA\t1\t0\n", "line 2 column 3: 'K' is not one of the header's"},
      {head + "a1\t0\tA\tQ\t1\t0\n", "line 2 column 4: 'Q'"},
      {head + "a1\t0\tA\tA\t1\t0\na1\t0\tA\tA\t1\t0\n", "line 3: room 'a1' already on line 2"},
  };
  for (const auto& [text, want] : cases) {
    auto t = ParsePredictions(text, "p.tsv");
    ASSERT_FALSE(t.ok()) << "accepted: " << text;
    EXPECT_EQ(t.status().code(), StatusCode::kInvalidArgument) << text;
    EXPECT_NE(t.status().ToString().find(want), std::string::npos)
        << t.status().ToString() << "\nwanted: " << want;
    EXPECT_NE(t.status().ToString().find("p.tsv"), std::string::npos);
  }
  auto missing = ReadPredictions("/nonexistent/report");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/nonexistent/report"), std::string::npos);
}

}  // namespace
}  // namespace roomcat::eval
