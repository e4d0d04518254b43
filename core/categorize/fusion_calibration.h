#ifndef ROOMCAT_CORE_CATEGORIZE_FUSION_CALIBRATION_H_
#define ROOMCAT_CORE_CATEGORIZE_FUSION_CALIBRATION_H_

// What a dictionary learns about fusing its two modalities (docs/spec.md
// §10.1): for one laser rule, the weight w of eq. (9) chosen on the training
// rooms' answers (each scored without its own room's exemplars) and the
// recall balance of the fused answers at that w. The evaluation measured
// both per fold (docs/experiments/2026-12-17-recall-balance-after-pool.md);
// training learns them so that the server answers the same way.

#include <optional>
#include <vector>

#include "core/categorize/distribution.h"
#include "core/common/status.h"

namespace roomcat::categorize {

struct FusionCalibration {
  LaserVote vote = LaserVote::kMean;
  bool temperature = false;    // laser softmax(μ/τ) on
  bool laser_balance = false;  // the laser recall balance applied before the pool
  double laser_weight = kPaperLaserWeight;  // w of eq. (9)
  bool weight_fitted = true;   // false: w was fixed by the caller (roomcat train --laser-weight)
  std::vector<double> fused_balance;  // one per category, > 0; empty = none
  int rooms = 0;                      // training rooms with both answers
};

// Mean per-category recall and accuracy (both in %) of the MAP answers of
// `rooms` (an unavailable answer is wrong); categories without a room do not
// count. INVALID_ARGUMENT when sizes differ or there is no room.
struct RecallScore {
  double msr = 0;
  double acc = 0;
};
Result<RecallScore> ScoreAnswers(const std::vector<Distribution>& rooms,
                                 const std::vector<CategoryId>& labels, int k);

// The w in {0, step, …, 1} whose fused answers score best: highest Msr, then
// highest Acc, then the w nearest 0.5 (ties are common on small sets; the
// middle is the least committal). The evaluation chooses w with it too, so
// the server's w is chosen as the measured one was.
Result<double> ChooseFusionWeight(const std::vector<Distribution>& laser,
                                  const std::vector<Distribution>& vision,
                                  const std::vector<CategoryId>& labels, int k,
                                  double step = 0.01);

// w (ChooseFusionWeight, or `fixed_weight`), then the fused answers' recall
// balance at w (FitRecallBalance, λ = 0, as the evaluation fits it). Only
// rooms with both answers available count; fewer than two such rooms, or a
// category without one, gives no fused balance and (unless fixed) the
// default w. The returned rule fields (vote, temperature, laser_balance)
// are left for the caller to set.
Result<FusionCalibration> FitFusionCalibration(const std::vector<Distribution>& laser,
                                               const std::vector<Distribution>& vision,
                                               const std::vector<CategoryId>& labels, int k,
                                               std::optional<double> fixed_weight,
                                               double default_weight);

}  // namespace roomcat::categorize

#endif  // ROOMCAT_CORE_CATEGORIZE_FUSION_CALIBRATION_H_
