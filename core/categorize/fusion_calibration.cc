#include "core/categorize/fusion_calibration.h"

#include <cmath>
#include <string>

#include "core/categorize/recall_balance.h"

namespace roomcat::categorize {

Result<RecallScore> ScoreAnswers(const std::vector<Distribution>& rooms,
                                 const std::vector<CategoryId>& labels, int k) {
  if (rooms.size() != labels.size()) {
    return InvalidArgumentError(std::to_string(rooms.size()) + " answers but " +
                                std::to_string(labels.size()) + " labels");
  }
  if (rooms.empty()) return InvalidArgumentError("no room to score");
  std::vector<int> total(k, 0), right(k, 0);
  int correct = 0;
  for (std::size_t r = 0; r < rooms.size(); ++r) {
    const CategoryId c = labels[r];
    if (c < 0 || c >= k) {
      return InvalidArgumentError("room " + std::to_string(r) + " has category " +
                                  std::to_string(c) + " outside [0, " + std::to_string(k) + ")");
    }
    ++total[c];
    if (rooms[r].available && rooms[r].Map() == c) {
      ++right[c];
      ++correct;
    }
  }
  RecallScore s;
  int present = 0;
  for (int c = 0; c < k; ++c) {
    if (total[c] == 0) continue;
    s.msr += 100.0 * right[c] / total[c];
    ++present;
  }
  s.msr /= present;
  s.acc = 100.0 * correct / static_cast<double>(rooms.size());
  return s;
}

Result<double> ChooseFusionWeight(const std::vector<Distribution>& laser,
                                  const std::vector<Distribution>& vision,
                                  const std::vector<CategoryId>& labels, int k, double step) {
  if (!(step > 0 && step <= 1)) {
    return InvalidArgumentError("fusion weight step must be in (0, 1], got " +
                                std::to_string(step));
  }
  if (laser.size() != vision.size()) {
    return InvalidArgumentError(std::to_string(laser.size()) + " laser answers but " +
                                std::to_string(vision.size()) + " vision answers");
  }
  constexpr double kTie = 1e-9;
  double best_w = 0;
  RecallScore best{-1, -1};
  const int steps = static_cast<int>(std::lround(1.0 / step));
  std::vector<Distribution> fused(laser.size());
  for (int s = 0; s <= steps; ++s) {
    const double w = std::min(1.0, s * step);
    for (std::size_t r = 0; r < laser.size(); ++r) {
      RC_ASSIGN_OR_RETURN(fused[r], Fuse(laser[r], vision[r], w));
    }
    RC_ASSIGN_OR_RETURN(RecallScore score, ScoreAnswers(fused, labels, k));
    const double dm = score.msr - best.msr;
    const double da = score.acc - best.acc;
    if (dm > kTie || (std::abs(dm) <= kTie && da > kTie) ||
        (std::abs(dm) <= kTie && std::abs(da) <= kTie &&
         std::abs(w - 0.5) < std::abs(best_w - 0.5))) {
      best = score;
      best_w = w;
    }
  }
  return best_w;
}

Result<FusionCalibration> FitFusionCalibration(const std::vector<Distribution>& laser,
                                               const std::vector<Distribution>& vision,
                                               const std::vector<CategoryId>& labels, int k,
                                               std::optional<double> fixed_weight,
                                               double default_weight) {
  if (laser.size() != labels.size() || vision.size() != labels.size()) {
    return InvalidArgumentError(std::to_string(labels.size()) + " labels but " +
                                std::to_string(laser.size()) + " laser and " +
                                std::to_string(vision.size()) + " vision answers");
  }
  std::vector<Distribution> l, v;
  std::vector<CategoryId> y;
  std::vector<bool> seen(k, false);
  for (std::size_t r = 0; r < labels.size(); ++r) {
    if (!laser[r].available || !vision[r].available) continue;
    l.push_back(laser[r]);
    v.push_back(vision[r]);
    y.push_back(labels[r]);
    if (labels[r] >= 0 && labels[r] < k) seen[labels[r]] = true;
  }
  FusionCalibration out;
  out.rooms = static_cast<int>(y.size());
  out.weight_fitted = !fixed_weight.has_value();
  out.laser_weight = fixed_weight.value_or(default_weight);
  bool every_category = true;
  for (bool s : seen) every_category = every_category && s;
  if (y.size() < 2 || !every_category) {
    out.weight_fitted = false;
    return out;
  }
  if (!fixed_weight) {
    RC_ASSIGN_OR_RETURN(out.laser_weight, ChooseFusionWeight(l, v, y, k));
  }
  std::vector<Distribution> fused(y.size());
  for (std::size_t r = 0; r < y.size(); ++r) {
    RC_ASSIGN_OR_RETURN(fused[r], Fuse(l[r], v[r], out.laser_weight));
  }
  RC_ASSIGN_OR_RETURN(out.fused_balance, FitRecallBalance(fused, y, k));
  return out;
}

}  // namespace roomcat::categorize
