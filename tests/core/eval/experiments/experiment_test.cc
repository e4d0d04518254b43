// The experiments' one list of names: the parser, the error message and the
// help text all name every experiment.

#include "core/eval/experiments/experiment.h"

#include <gtest/gtest.h>

#include <string>

namespace roomcat::eval {
namespace {

constexpr Experiment kAll[] = {Experiment::kTourLength,    Experiment::kDictionary,
                               Experiment::kFusion,        Experiment::kBaselines,
                               Experiment::kNormalization, Experiment::kSeparability,
                               Experiment::kService};

TEST(ExperimentTest, EveryNameParsesBackToItsExperiment) {
  for (Experiment e : kAll) {
    auto parsed = ParseExperiment(ExperimentName(e));
    ASSERT_TRUE(parsed.ok()) << ExperimentName(e) << ": " << parsed.status().ToString();
    EXPECT_EQ(*parsed, e) << ExperimentName(e);
  }
}

TEST(ExperimentTest, AnUnknownNameIsRefusedListingEveryKnownOne) {
  auto parsed = ParseExperiment("nonsense");
  ASSERT_FALSE(parsed.ok());
  const std::string m = parsed.status().message();
  EXPECT_NE(m.find("unknown experiment 'nonsense'"), std::string::npos) << m;
  for (Experiment e : kAll) {
    EXPECT_NE(m.find(std::string(ExperimentName(e))), std::string::npos) << m;
  }
  EXPECT_FALSE(ParseExperiment("").ok());
  EXPECT_FALSE(ParseExperiment("Fusion").ok()) << "names are case-sensitive, as the flags";
}

TEST(ExperimentTest, TheHelpTextDescribesEveryExperimentOnItsOwnLine) {
  const std::string help = ExperimentHelp();
  for (Experiment e : kAll) {
    const std::string line = "\n    " + std::string(ExperimentName(e)) + "  ";
    EXPECT_NE(("\n" + help).find(line), std::string::npos) << ExperimentName(e) << "\n" << help;
  }
  EXPECT_EQ(help.back(), '\n');
}

}  // namespace
}  // namespace roomcat::eval
