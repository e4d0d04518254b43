#ifndef ROOMCAT_CORE_EVAL_LASER_VARIANTS_H_
#define ROOMCAT_CORE_EVAL_LASER_VARIANTS_H_

// Variants of the laser model compared under cross-validation (issue 8): the
// normalisation of ψ (matching::PsiNormalization) and the per-category
// calibration of eq. (8) (LaserData::calibrate_per_category). All are derived
// from one cached matrix of raw matching scores, so no graph is matched
// again. A variant is chosen honestly either a priori or per outer fold by an
// inner cross-validation over that fold's training rooms only.

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/categorize/distribution.h"
#include "core/categorize/trainer.h"
#include "core/common/status.h"
#include "core/common/thread_pool.h"
#include "core/eval/cross_validation.h"
#include "core/eval/folds.h"
#include "core/matching/matching_options.h"

namespace roomcat::eval {

struct LaserVariant {
  matching::PsiNormalization normalization =
      matching::PsiNormalization::kProduct;
  bool calibrate = false;
  categorize::LaserVote vote = categorize::LaserVote::kMean;
  std::string Name() const;  // e.g. "product", "min+cal", "product+best"
};

// The variant a Name() spells: a normalisation ("product" | "min"), then
// optionally "+cal", then optionally "+best" (the mean vote otherwise).
Result<LaserVariant> ParseLaserVariant(std::string_view name);

// The ψ matrix (n×n, row-major) under `mode`, from the raw scores (n×n)
// and each graph's node count: exactly the ψ the matcher returns with that
// option.
Result<std::vector<double>> NormalizedPsi(const std::vector<double>& score,
                                          const std::vector<int>& nodes,
                                          matching::PsiNormalization mode);

struct VariantChoiceOptions {
  // Inner folds evaluated per outer fold (seeded subset; 0 = all).
  int max_inner_folds = 0;
  uint64_t seed = 1;
  Status Validate() const;
};

struct VariantChoice {
  std::vector<int> fold_variant;    // per outer fold: the chosen index
  std::vector<Distribution> rooms;  // outer predictions of the chosen ones
  std::vector<int> times_chosen;    // per variant
  int64_t inner_folds_run = 0;
};

// For every outer fold: each variant (same rooms and LMVGs, its own ψ and
// calibration flag) is scored by inner leave-one-group-out over the fold's
// training rooms (Msr of the inner predictions, ties → Acc → lower index,
// so list the default first); the best one then predicts the outer test
// rooms. The outer test rooms are never scored while choosing.
Result<VariantChoice> CrossValidateWithInnerChoice(
    const std::vector<LaserData>& variants,
    const std::vector<int>& group_of_room, const std::vector<Fold>& folds,
    categorize::DictionaryMethod method,
    const categorize::TrainerOptions& options,
    const VariantChoiceOptions& choice, ThreadPool* pool,
    const std::function<void(int, int)>& progress = nullptr);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_LASER_VARIANTS_H_
