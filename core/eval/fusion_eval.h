#ifndef ROOMCAT_CORE_EVAL_FUSION_EVAL_H_
#define ROOMCAT_CORE_EVAL_FUSION_EVAL_H_

// Scoring cross-validated predictions and choosing the fusion weight w of
// eq. (9) (SPEC §10): the paper's sweep of w over 0 → 1 scored on the test
// rooms themselves (paper §7.3.3; optimistic), and w chosen per outer fold by
// an inner cross-validation over that fold's training rooms only.

#include <cstdint>
#include <vector>

#include "core/categorize/distribution.h"
#include "core/eval/cross_validation.h"
#include "core/eval/metrics.h"

namespace roomcat::eval {

// The MAP answer of every room (no answer for an unavailable distribution).
Result<ConfusionMatrix> Confusion(const std::vector<Distribution>& rooms,
                                  const std::vector<CategoryId>& labels,
                                  int num_categories);

struct WeightPoint {
  double w = 0;
  Measures measures;
};

struct FusionWeightOptions {
  double step = 0.01;  // sweep step of w (paper: 0.01)
  // Inner folds evaluated per outer fold (seeded subset; 0 = all): bounds the
  // inner cross-validation's cost (each inner fold selects a laser
  // dictionary).
  int max_inner_folds = 0;
  uint64_t seed = 1;
  Status Validate() const;
};

// Measures of the fused answers of `rooms` (indices) for every w on the grid
// (the report's sweep; the best w is categorize::ChooseFusionWeight's).
Result<std::vector<WeightPoint>> SweepWeights(
    const std::vector<Distribution>& laser,
    const std::vector<Distribution>& vision,
    const std::vector<CategoryId>& labels, const std::vector<int>& rooms,
    int num_categories, double step);

Result<std::vector<Distribution>> FuseAll(
    const std::vector<Distribution>& laser,
    const std::vector<Distribution>& vision,
    const std::vector<double>& weight_per_room);

struct InnerCvWeights {
  std::vector<double> fold_weight;  // per outer fold
  std::vector<double> room_weight;  // per room (its outer fold's w)
  // The recall balance of the fused answers (FitRecallBalance on the inner
  // predictions fused at the fold's w): per outer fold, and per room (its
  // outer fold's; empty for a room no fold tests).
  std::vector<std::vector<double>> fold_balance;
  std::vector<std::vector<double>> room_balance;
  int64_t inner_folds_run = 0;
};

// For every outer fold: inner leave-one-group-out over its training rooms
// (laser: a dictionary from the inner training rooms; vision: the greedy
// dictionary without the outer and inner held-out groups, τ of the outer
// fold), then w = categorize::ChooseFusionWeight of the inner predictions
// (training's rule: highest Msr, then Acc, then nearest 0.5), then the recall
// balance of those inner predictions fused at w (ApplyRecallBalance on the
// fused answer of an outer test room: the laser balance's idea applied after
// the pool, so that it also undoes vision's category bias). The outer test
// rooms are never scored while w or the balance is chosen.
Result<InnerCvWeights> ChooseWeightsByInnerCv(
    const LaserData& laser, const VisionData& vision,
    const VisionNeighbours& nn, const std::vector<int>& group_of_room,
    const std::vector<Fold>& folds, const std::vector<double>& fold_temperature,
    categorize::DictionaryMethod method,
    const categorize::TrainerOptions& options,
    const FusionWeightOptions& weights, ThreadPool* pool,
    const std::function<void(int, int)>& progress = nullptr);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_FUSION_EVAL_H_
