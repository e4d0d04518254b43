#ifndef ROOMCAT_CORE_EVAL_METRICS_H_
#define ROOMCAT_CORE_EVAL_METRICS_H_

// Confusion matrices and the paper's three measures (paper §7.1.5, SPEC §11):
//   Msr — mean success rate: the mean of the diagonal of the row-normalized
//         confusion matrix (in %), i.e. the mean per-category recall;
//   Acc — accuracy: correctly categorized test rooms over all test rooms (%);
//   Std — the standard deviation of the diagonal entries (in %), with the
//         n−1 (sample) denominator: that is what reproduces the paper's
//         figures (Table 3 MCABE diagonal → Std 23.50 as in Table 2).
// Categories with no test room have no row; they are left out of Msr/Std
// (and reported as such) rather than counted as 0 %.

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/categories.h"
#include "core/common/status.h"

namespace roomcat::eval {

class ConfusionMatrix {
 public:
  explicit ConfusionMatrix(int num_categories);

  // One test sample of category `truth` answered `predicted`; predicted = -1
  // means "no answer" (e.g. a room that gave no LMVG), always wrong.
  Status Add(CategoryId truth, CategoryId predicted);

  int num_categories() const { return k_; }
  int count(CategoryId truth, CategoryId predicted) const;
  int no_answer(CategoryId truth) const { return no_answer_[truth]; }
  int row_total(CategoryId truth) const;
  int total() const;
  int correct() const;
  bool has_no_answers() const;

  // Entry (truth, predicted) in % of the truth row; 0 for an empty row.
  double Percent(CategoryId truth, CategoryId predicted) const;
  double NoAnswerPercent(CategoryId truth) const;

 private:
  int k_;
  std::vector<int> counts_;  // k_ × k_, row-major, row = truth
  std::vector<int> no_answer_;
};

struct Measures {
  double msr = 0;  // %
  double acc = 0;  // %
  double std = 0;  // %
  int rows = 0;    // categories with at least one test sample
};

// Msr, Std over the given diagonal entries (in %); INVALID_ARGUMENT if empty.
Result<Measures> MeasuresFromDiagonal(const std::vector<double>& diagonal);
// All three from a matrix; INVALID_ARGUMENT when it holds no sample.
Result<Measures> ComputeMeasures(const ConfusionMatrix& m);

// How much the measures move with the draw of test rooms: a stratified
// bootstrap that resamples each category's test rooms with replacement (so
// every category keeps its number of rooms, as a dataset preset fixes them)
// and takes the percentile interval of each measure. With six corridors, one
// room is 16.7 points of that row; this says whether a target a point away
// is within the noise. Deterministic under `seed`.
struct MeasuresInterval {
  double level = 0.95;
  int resamples = 0;
  Measures lo, hi;  // per measure, the (1-level)/2 and (1+level)/2 quantiles
};
Result<MeasuresInterval> BootstrapMeasures(const ConfusionMatrix& m, int resamples = 2000,
                                           uint64_t seed = 1, double level = 0.95);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_METRICS_H_
