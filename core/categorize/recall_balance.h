#ifndef ROOMCAT_CORE_CATEGORIZE_RECALL_BALANCE_H_
#define ROOMCAT_CORE_CATEGORIZE_RECALL_BALANCE_H_

// The recall balance (not in the paper): per-category weights on a room's
// distribution, p_i ∝ w_i p_i, fitted on training rooms to maximize their
// mean per-category recall. Eq. (8) favours categories whose exemplars
// resemble everything, and Msr / Std reward equal recalls
// (docs/experiments/2026-12-14-ten-draws.md). Used by the evaluation (per
// fold, `--laser-balance`, and after the fusion pool) and by training (the
// dictionary's laser balance, `laser { balance: true }`).

#include <vector>

#include "core/categorize/distribution.h"
#include "core/common/status.h"

namespace roomcat::categorize {

// Log-weights b (one per category) that maximize the mean per-category
// recall of argmax_i (log p_i + b_i) over `rooms` (true categories in
// `labels`; unavailable rooms are skipped), by coordinate ascent over the
// grid {-3, -2.9, …, 3}, at most 10 rounds over the categories; ties keep
// the smaller |b_i|, so where nothing is gained the distributions stay as
// they are (b = 0). Returns w = exp(b). A local optimum on the grid.
//
// `std_penalty` λ ≥ 0: maximize Msr − λ·Std of those recalls instead (both
// in %, Std with the n−1 denominator as in eval/metrics.h), so that a
// balance which buys mean recall by starving one category loses to a more
// even one. λ = 0 is the plain mean recall. INVALID_ARGUMENT for λ < 0 or
// not finite.
Result<std::vector<double>> FitRecallBalance(const std::vector<Distribution>& rooms,
                                             const std::vector<CategoryId>& labels, int k,
                                             double std_penalty = 0.0);

// p_i ∝ w_i p_i; unavailable distributions are returned as they are.
// INVALID_ARGUMENT when w and p differ in size.
Result<Distribution> ApplyRecallBalance(const Distribution& d, const std::vector<double>& w);

}  // namespace roomcat::categorize

#endif  // ROOMCAT_CORE_CATEGORIZE_RECALL_BALANCE_H_
