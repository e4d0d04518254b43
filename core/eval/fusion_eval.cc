#include "core/eval/fusion_eval.h"

#include <algorithm>
#include <cmath>

#include "core/categorize/fusion_calibration.h"
#include "core/common/options.h"

namespace roomcat::eval {

Result<ConfusionMatrix> Confusion(const std::vector<Distribution>& rooms,
                                  const std::vector<CategoryId>& labels,
                                  int num_categories) {
  if (rooms.size() != labels.size()) {
    return InvalidArgumentError("distributions and labels differ in count");
  }
  ConfusionMatrix m(num_categories);
  for (size_t r = 0; r < rooms.size(); ++r) {
    RC_RETURN_IF_ERROR(
        m.Add(labels[r], rooms[r].available ? rooms[r].Map() : -1));
  }
  return m;
}

Status FusionWeightOptions::Validate() const {
  RC_RETURN_IF_ERROR(CheckRange("fusion.step", step, 1e-6, 1));
  if (max_inner_folds < 0)
    return InvalidArgumentError("fusion.max_inner_folds must be >= 0");
  return Status::Ok();
}

Result<std::vector<WeightPoint>> SweepWeights(
    const std::vector<Distribution>& laser,
    const std::vector<Distribution>& vision,
    const std::vector<CategoryId>& labels, const std::vector<int>& rooms,
    int num_categories, double step) {
  RC_RETURN_IF_ERROR(CheckRange("step", step, 1e-6, 1));
  std::vector<WeightPoint> out;
  const int steps = static_cast<int>(std::lround(1.0 / step));
  for (int s = 0; s <= steps; ++s) {
    const double w = std::min(1.0, s * step);
    ConfusionMatrix m(num_categories);
    for (int r : rooms) {
      RC_ASSIGN_OR_RETURN(Distribution f,
                          categorize::Fuse(laser[r], vision[r], w));
      RC_RETURN_IF_ERROR(m.Add(labels[r], f.available ? f.Map() : -1));
    }
    RC_ASSIGN_OR_RETURN(Measures ms, ComputeMeasures(m));
    out.push_back({w, ms});
  }
  return out;
}

Result<std::vector<Distribution>> FuseAll(
    const std::vector<Distribution>& laser,
    const std::vector<Distribution>& vision,
    const std::vector<double>& weight_per_room) {
  std::vector<Distribution> out;
  for (size_t r = 0; r < laser.size(); ++r) {
    RC_ASSIGN_OR_RETURN(Distribution f, categorize::Fuse(laser[r], vision[r],
                                                         weight_per_room[r]));
    out.push_back(std::move(f));
  }
  return out;
}

Result<InnerCvWeights> ChooseWeightsByInnerCv(
    const LaserData& laser, const VisionData& vision,
    const VisionNeighbours& nn, const std::vector<int>& group_of_room,
    const std::vector<Fold>& folds, const std::vector<double>& fold_temperature,
    categorize::DictionaryMethod method,
    const categorize::TrainerOptions& options,
    const FusionWeightOptions& weights, ThreadPool* pool,
    const std::function<void(int, int)>& progress) {
  RC_RETURN_IF_ERROR(weights.Validate());
  const int k = laser.num_categories;
  InnerCvWeights out;
  out.fold_weight.assign(folds.size(), 0);
  out.room_weight.assign(laser.room_label.size(), 0);
  out.fold_balance.assign(folds.size(), {});
  out.room_balance.assign(laser.room_label.size(), {});
  RC_ASSIGN_OR_RETURN(
      out.inner_folds_run,
      ForEachOuterFold(
          folds, group_of_room, weights.max_inner_folds, weights.seed, pool,
          [&](size_t f, const Fold& outer, const std::vector<Fold>& inner) -> Status {
            std::vector<Distribution> l(laser.room_label.size(), Distribution::Unavailable(k));
            std::vector<Distribution> v(laser.room_label.size(), Distribution::Unavailable(k));
            std::vector<int> scored;
            for (const Fold& in : inner) {
              RC_ASSIGN_OR_RETURN(std::vector<Distribution> ld,
                                  LaserTrainPredict(laser, in.train, in.test, method, options));
              for (size_t t = 0; t < in.test.size(); ++t) {
                const int r = in.test[t];
                l[r] = ld[t];
                RC_ASSIGN_OR_RETURN(
                    v[r], VisionPredict(vision, nn, r, outer.group, fold_temperature[f]));
                scored.push_back(r);
              }
            }
            std::vector<Distribution> scored_l, scored_v;
            std::vector<CategoryId> labels;
            for (int r : scored) {
              scored_l.push_back(l[r]);
              scored_v.push_back(v[r]);
              labels.push_back(laser.room_label[r]);
            }
            // The rule training uses, so that the measured w is the served one.
            RC_ASSIGN_OR_RETURN(const double w, categorize::ChooseFusionWeight(
                                                    scored_l, scored_v, labels, k, weights.step));
            std::vector<Distribution> fused;
            for (size_t i = 0; i < scored.size(); ++i) {
              RC_ASSIGN_OR_RETURN(Distribution d, categorize::Fuse(scored_l[i], scored_v[i], w));
              fused.push_back(std::move(d));
            }
            RC_ASSIGN_OR_RETURN(std::vector<double> balance, categorize::FitRecallBalance(fused, labels, k));
            out.fold_weight[f] = w;
            for (int r : outer.test) {
              out.room_weight[r] = w;
              out.room_balance[r] = balance;
            }
            out.fold_balance[f] = std::move(balance);
            return Status::Ok();
          },
          progress));
  return out;
}

}  // namespace roomcat::eval
