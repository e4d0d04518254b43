#ifndef ROOMCAT_CORE_BASELINES_TRAINING_SET_H_
#define ROOMCAT_CORE_BASELINES_TRAINING_SET_H_

// Checks and bookkeeping shared by the baselines: validating training rooms,
// one-vs-rest sample weights, and turning per-class scores into the
// distribution RoomClassifier::Predict returns.

#include <vector>

#include "core/categorize/trainer.h"
#include "core/common/categories.h"
#include "core/common/status.h"

namespace roomcat::baselines {

// INVALID_ARGUMENT for no rooms, a null session, a category outside
// `categories`, or fewer than two distinct categories (`what` names the
// baseline in the message).
Status ValidateTrainingRooms(const std::vector<categorize::TrainingRoom>& rooms,
                             const CategorySet& categories, const char* what);

// Categories with at least one usable training example (`labels` of the
// kept examples), in CategorySet order. FAILED_PRECONDITION when fewer than
// two remain.
Result<std::vector<CategoryId>> TrainableCategories(
    const std::vector<CategoryId>& labels, const CategorySet& categories,
    const char* what);

// One-vs-rest weights for `positive`: base[i] rescaled so that positives and
// negatives each sum to 1 when `balance` (else unchanged but normalized to
// sum 2). Both classes must be present.
std::vector<float> OneVsRestWeights(const std::vector<float>& base,
                                    const std::vector<CategoryId>& labels,
                                    CategoryId positive, bool balance);

// Indices of the scans a baseline looks at: every `stride`-th of `n`, then
// (when more than `max_scans` > 0 remain) `max_scans` of those evenly spaced.
std::vector<int> PickScans(int n, int stride, int max_scans);

// The uniform distribution over `num_categories`.
std::vector<double> Uniform(int num_categories);

// Normalizes non-negative `p` to sum 1; all-zero gives uniform over the
// entries flagged in `support` (or all entries when `support` is empty).
std::vector<double> Normalized(std::vector<double> p,
                               const std::vector<CategoryId>& support);

}  // namespace roomcat::baselines

#endif  // ROOMCAT_CORE_BASELINES_TRAINING_SET_H_
