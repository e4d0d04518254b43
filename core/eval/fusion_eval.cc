#include "core/eval/fusion_eval.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <random>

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

WeightPoint BestWeight(const std::vector<WeightPoint>& sweep) {
  WeightPoint best = sweep.front();
  constexpr double kTie = 1e-9;
  for (const WeightPoint& p : sweep) {
    const double dm = p.measures.msr - best.measures.msr;
    const double da = p.measures.acc - best.measures.acc;
    if (dm > kTie || (std::abs(dm) <= kTie && da > kTie) ||
        (std::abs(dm) <= kTie && std::abs(da) <= kTie &&
         std::abs(p.w - 0.5) < std::abs(best.w - 0.5))) {
      best = p;
    }
  }
  return best;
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
  std::vector<Status> status(folds.size());
  std::vector<int64_t> inner_run(folds.size(), 0);
  std::mutex mutex;
  int done = 0;
  ParallelFor(pool, folds.size(), [&](size_t f) {
    const Fold& outer = folds[f];
    std::vector<Fold> inner = InnerFolds(outer.train, group_of_room);
    if (weights.max_inner_folds > 0 &&
        static_cast<int>(inner.size()) > weights.max_inner_folds) {
      std::mt19937_64 rng(weights.seed * 1000003ull +
                          static_cast<uint64_t>(outer.group));
      std::shuffle(inner.begin(), inner.end(), rng);
      inner.resize(weights.max_inner_folds);
    }
    std::vector<Distribution> l(laser.room_label.size(),
                                Distribution::Unavailable(k));
    std::vector<Distribution> v(laser.room_label.size(),
                                Distribution::Unavailable(k));
    std::vector<int> scored;
    for (const Fold& in : inner) {
      auto ld = LaserTrainPredict(laser, in.train, in.test, method, options);
      if (!ld.ok()) {
        status[f] = ld.status().WithContext("outer fold " + std::to_string(f));
        return;
      }
      for (size_t t = 0; t < in.test.size(); ++t) {
        const int r = in.test[t];
        l[r] = (*ld)[t];
        auto vd =
            VisionPredict(vision, nn, r, outer.group, fold_temperature[f]);
        if (!vd.ok()) {
          status[f] = vd.status();
          return;
        }
        v[r] = *vd;
        scored.push_back(r);
      }
    }
    auto sweep = SweepWeights(l, v, laser.room_label, scored, k, weights.step);
    if (!sweep.ok()) {
      status[f] = sweep.status().WithContext("outer fold " + std::to_string(f));
      return;
    }
    out.fold_weight[f] = BestWeight(*sweep).w;
    for (int r : outer.test) out.room_weight[r] = out.fold_weight[f];
    inner_run[f] = static_cast<int64_t>(inner.size());
    std::lock_guard<std::mutex> lock(mutex);
    if (progress) progress(++done, static_cast<int>(folds.size()));
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);
  for (int64_t n : inner_run) out.inner_folds_run += n;
  return out;
}

}  // namespace roomcat::eval
