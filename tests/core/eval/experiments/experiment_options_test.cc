// ExperimentOptions::Validate: every option an experiment would ignore is
// refused by its flag's name, without argv and before any room is read.

#include "core/eval/experiments/experiment_options.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

namespace roomcat::eval {
namespace {

struct Case {
  std::string what;
  std::function<void(ExperimentOptions&)> set;
  std::string expected;  // a part of the message
};

TEST(ExperimentOptionsTest, TheDefaultsOfEveryExperimentAreValid) {
  for (Experiment e : {Experiment::kTourLength, Experiment::kDictionary, Experiment::kFusion,
                       Experiment::kBaselines, Experiment::kNormalization,
                       Experiment::kSeparability}) {
    ExperimentOptions o;
    o.experiment = e;
    EXPECT_TRUE(o.Validate().ok()) << ExperimentName(e) << ": " << o.Validate().ToString();
  }
}

TEST(ExperimentOptionsTest, OptionsAnExperimentWouldIgnoreAreRefusedByName) {
  using DM = categorize::DictionaryMethod;
  const std::vector<Case> cases = {
      {"vote for baselines",
       [](ExperimentOptions& o) {
         o.experiment = Experiment::kBaselines;
         o.laser_vote_given = true;
       },
       "--laser-vote does not apply to --experiment baselines (the baselines have no eq. (8) vote)"},
      {"temperature for baselines",
       [](ExperimentOptions& o) {
         o.experiment = Experiment::kBaselines;
         o.laser_temperature = true;
       },
       "--laser-temperature does not apply"},
      {"vote for normalization",
       [](ExperimentOptions& o) {
         o.experiment = Experiment::kNormalization;
         o.laser_vote_given = true;
       },
       "--variants, e.g. product+best"},
      {"vote for separability",
       [](ExperimentOptions& o) {
         o.experiment = Experiment::kSeparability;
         o.laser_vote_given = true;
       },
       "--laser-vote does not apply to --experiment separability"},
      {"balance for separability",
       [](ExperimentOptions& o) {
         o.experiment = Experiment::kSeparability;
         o.laser_balance = true;
       },
       "it applies to dictionary, tour-length and fusion"},
      {"std penalty without balance",
       [](ExperimentOptions& o) { o.laser_balance_std_penalty_given = true; },
       "--laser-balance-std-penalty needs --laser-balance"},
      {"shape for separability",
       [](ExperimentOptions& o) {
         o.experiment = Experiment::kSeparability;
         o.laser_shape = true;
       },
       "--laser-shape does not apply"},
      {"variants for fusion",
       [](ExperimentOptions& o) {
         o.experiment = Experiment::kFusion;
         o.variants.push_back({});
       },
       "--variants does not apply to --experiment fusion"},
      {"vision methods for tour-length",
       [](ExperimentOptions& o) {
         o.experiment = Experiment::kTourLength;
         o.vision_methods_given = true;
       },
       "--vision-methods does not apply to --experiment tour-length"},
      {"vision methods without vision",
       [](ExperimentOptions& o) {
         o.vision_methods_given = true;
         o.vision = false;
       },
       "--vision-methods and --no-vision contradict"},
      {"batch size without vision MCABE",
       [](ExperimentOptions& o) { o.vision_batch_size = 4000; },
       "only vision MCABE is batched"},
      {"batch size below the categories",
       [](ExperimentOptions& o) {
         o.vision_methods = {DM::kMcabe};
         o.vision_methods_given = true;
         o.vision_batch_size = 4;
       },
       "--vision-batch-size 4: a batch must hold a part of each of the 6 categories"},
      {"fold seed without K folds",
       [](ExperimentOptions& o) { o.fold_seed = 3; },
       "--fold-seed needs K folds"},
  };
  for (const Case& c : cases) {
    ExperimentOptions o;
    c.set(o);
    const Status s = o.Validate();
    EXPECT_FALSE(s.ok()) << c.what;
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << c.what;
    EXPECT_NE(s.message().find(c.expected), std::string::npos) << c.what << ": " << s.message();
  }
}

TEST(ExperimentOptionsTest, OptionsThatApplyAreAccepted) {
  ExperimentOptions o;
  o.experiment = Experiment::kDictionary;
  o.laser_balance = true;
  o.laser_balance_std_penalty_given = true;
  o.laser_balance_std_penalty = 2.5;
  o.vision_methods = {categorize::DictionaryMethod::kMcabe};
  o.vision_methods_given = true;
  o.vision_batch_size = 60;
  o.folds.k = 3;
  o.fold_seed = 5;
  EXPECT_TRUE(o.Validate().ok()) << o.Validate().ToString();
  ExperimentOptions n;
  n.experiment = Experiment::kNormalization;
  n.variants.push_back({});
  EXPECT_TRUE(n.Validate().ok()) << n.Validate().ToString();
}

}  // namespace
}  // namespace roomcat::eval
