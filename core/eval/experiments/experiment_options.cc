#include "core/eval/experiments/experiment_options.h"

#include <algorithm>

#include "core/common/categories.h"
#include "core/learning/minibatch.h"

namespace roomcat::eval {
namespace {

Status Refuse(Experiment x, const std::string& option, const std::string& why) {
  return InvalidArgumentError(option + " does not apply to --experiment " +
                              std::string(ExperimentName(x)) + " (" + why + ")");
}

bool IsLaserVoteExperiment(Experiment x) {
  return x == Experiment::kDictionary || x == Experiment::kTourLength || x == Experiment::kFusion;
}

}  // namespace

Status ExperimentOptions::Validate() const {
  const Experiment x = experiment;
  if (fold_seed && folds.k == 0) {
    return InvalidArgumentError(
        "--fold-seed needs K folds (--folds room:K or flat:K); "
        "one fold per room or flat has nothing to shuffle");
  }
  if (x == Experiment::kBaselines && (laser_vote_given || laser_temperature || laser_shape)) {
    return Refuse(x,
                  laser_vote_given    ? "--laser-vote"
                  : laser_temperature ? "--laser-temperature"
                                      : "--laser-shape",
                  "the baselines have no eq. (8) vote");
  }
  if (laser_vote_given && x == Experiment::kNormalization)
    return Refuse(x, "--laser-vote", "its votes come from --variants, e.g. product+best");
  if (laser_vote_given && x == Experiment::kSeparability)
    return Refuse(x, "--laser-vote", "it reports both votes");
  if (laser_balance && !IsLaserVoteExperiment(x))
    return Refuse(x, "--laser-balance", "it applies to dictionary, tour-length and fusion");
  if (laser_balance_std_penalty_given && !laser_balance)
    return InvalidArgumentError("--laser-balance-std-penalty needs --laser-balance");
  if (laser_shape && x == Experiment::kSeparability)
    return Refuse(x, "--laser-shape", "it reports both, without and with the shape term");
  if (!variants.empty() && x != Experiment::kNormalization)
    return Refuse(x, "--variants", "only the normalization experiment compares variants");
  if (vision_methods_given && x != Experiment::kDictionary)
    return Refuse(x, "--vision-methods",
                  "only the dictionary experiment compares vision dictionaries");
  const bool vision_mcabe =
      std::find(vision_methods.begin(), vision_methods.end(),
                categorize::DictionaryMethod::kMcabe) != vision_methods.end();
  if (vision_batch_size && !(x == Experiment::kDictionary && vision_mcabe)) {
    return InvalidArgumentError(
        "--vision-batch-size needs --experiment dictionary with "
        "--vision-methods including mcabe (only vision MCABE is batched)");
  }
  if (vision_batch_size) {
    learning::MiniBatchOptions batching;
    batching.batch_size = *vision_batch_size;
    Status v = batching.Validate();
    const int k = CategorySet::Default().size();
    if (v.ok() && batching.batch_size < k) {
      v = InvalidArgumentError("a batch must hold a part of each of the " + std::to_string(k) +
                               " categories");
    }
    if (!v.ok()) {
      return InvalidArgumentError("--vision-batch-size " + std::to_string(batching.batch_size) +
                                  ": " + v.message());
    }
  }
  if (vision_methods_given && !vision)
    return InvalidArgumentError("--vision-methods and --no-vision contradict each other");
  return Status::Ok();
}

}  // namespace roomcat::eval
