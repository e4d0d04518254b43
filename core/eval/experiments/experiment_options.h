#ifndef ROOMCAT_CORE_EVAL_EXPERIMENTS_EXPERIMENT_OPTIONS_H_
#define ROOMCAT_CORE_EVAL_EXPERIMENTS_EXPERIMENT_OPTIONS_H_

// What one `roomcat eval` run is asked to do, whoever parsed it (the CLI's
// flags, a test). Validate() holds every rule that refuses an option an
// experiment would ignore, so that it is refused, not dropped.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/categorize/trainer.h"
#include "core/common/status.h"
#include "core/eval/experiments/experiment.h"
#include "core/eval/folds.h"
#include "core/eval/laser_variants.h"

namespace roomcat::eval {

struct ExperimentOptions {
  Experiment experiment = Experiment::kDictionary;
  std::filesystem::path dataset, out;
  std::filesystem::path cache;  // ψ, LMVG and vision caches; empty: out/cache
  FoldPlan folds;               // leave-one-room-out unless set
  uint64_t seed = 1;            // MCABE, AP, the inner folds (and the folds' deal)
  // The deal of K folds; `seed` unless set, so that a figure run before
  // --fold-seed existed keeps its folds.
  std::optional<uint64_t> fold_seed;
  uint64_t FoldSeed() const { return fold_seed.value_or(seed); }
  int threads = 2;  // the calling thread and threads - 1 pool workers
  std::vector<int> tour_lengths = {100, 150, 200, 225, 250};
  bool tour_lengths_given = false;  // normalization, separability: the first one, else the pipeline's
  std::vector<categorize::DictionaryMethod> methods = {
      categorize::DictionaryMethod::kGreedy, categorize::DictionaryMethod::kAffinityPropagation,
      categorize::DictionaryMethod::kMcabe};
  // Vision dictionaries of the dictionary experiment: AP and MCABE are
  // learned once per fold (greedy needs no learning), so they are opt-in.
  std::vector<categorize::DictionaryMethod> vision_methods = {categorize::DictionaryMethod::kGreedy};
  bool vision_methods_given = false;
  std::optional<int> vision_batch_size;  // else TrainerOptions' default
  std::string vision_model = "yolo";     // yolo or builtin (ExperimentHooks resolves it)
  int max_images = 5;                    // first images of each room
  int inner_folds = 20;                  // per outer fold (0 = all)
  bool vision = true;
  // The normalization experiment's variant fixed before any run (issue 8),
  // and the variants it compares (empty: product, min, product+cal, min+cal).
  std::string a_priori_variant = "product";
  std::vector<LaserVariant> variants;
  // μ_i of eq. (8) in the dictionary, tour-length and fusion experiments.
  categorize::LaserVote laser_vote = categorize::LaserVote::kMean;
  bool laser_vote_given = false;
  // softmax(μ/τ) with τ fitted per fold instead of μ_i / Σ μ_j.
  bool laser_temperature = false;
  // Multiply each LMVG's distribution by p(shape | c), fitted per fold.
  bool laser_shape = false;
  // Per-category weights on the laser distribution fitted per fold to the
  // training rooms' mean recall (dictionary, tour-length, fusion).
  bool laser_balance = false;
  double laser_balance_std_penalty = 0;  // λ of FitRecallBalance
  bool laser_balance_std_penalty_given = false;

  // INVALID_ARGUMENT naming the option (as its flag) and why it does not
  // apply, or the contradiction.
  Status Validate() const;
};

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_EXPERIMENTS_EXPERIMENT_OPTIONS_H_
