#include "core/eval/laser_variants.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <random>

#include "core/eval/fusion_eval.h"
#include "core/eval/metrics.h"
#include "core/matching/graph_matcher.h"

namespace roomcat::eval {

std::string LaserVariant::Name() const {
  return std::string(matching::PsiNormalizationName(normalization)) +
         (calibrate ? "+cal" : "") +
         (vote == categorize::LaserVote::kBest ? "+best" : "");
}

Result<LaserVariant> ParseLaserVariant(std::string_view name) {
  LaserVariant v;
  std::string_view rest = name;
  auto strip = [&rest](std::string_view suffix) {
    if (rest.size() < suffix.size() ||
        rest.substr(rest.size() - suffix.size()) != suffix)
      return false;
    rest.remove_suffix(suffix.size());
    return true;
  };
  if (strip("+best")) v.vote = categorize::LaserVote::kBest;
  if (strip("+cal")) v.calibrate = true;
  auto norm = matching::ParsePsiNormalization(rest);
  if (!norm.ok()) {
    return InvalidArgumentError(
        "laser variant '" + std::string(name) +
        "' is not NORMALISATION[+cal][+best] with NORMALISATION product or "
        "min");
  }
  v.normalization = *norm;
  return v;
}

Result<std::vector<double>> NormalizedPsi(const std::vector<double>& score,
                                          const std::vector<int>& nodes,
                                          matching::PsiNormalization mode) {
  const size_t n = nodes.size();
  if (score.size() != n * n) {
    return InvalidArgumentError("scores and node counts differ in size");
  }
  std::vector<double> out(n * n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      out[i * n + j] =
          matching::NormalizePsi(score[i * n + j], nodes[i], nodes[j], mode);
    }
  }
  return out;
}

Status VariantChoiceOptions::Validate() const {
  if (max_inner_folds < 0)
    return InvalidArgumentError("variant.max_inner_folds must be >= 0");
  return Status::Ok();
}

Result<VariantChoice> CrossValidateWithInnerChoice(
    const std::vector<LaserData>& variants,
    const std::vector<int>& group_of_room, const std::vector<Fold>& folds,
    categorize::DictionaryMethod method,
    const categorize::TrainerOptions& options,
    const VariantChoiceOptions& choice, ThreadPool* pool,
    const std::function<void(int, int)>& progress) {
  RC_RETURN_IF_ERROR(choice.Validate());
  if (variants.empty()) return InvalidArgumentError("no laser variant");
  const int k = variants[0].num_categories;
  const size_t num_rooms = variants[0].room_label.size();
  VariantChoice out;
  out.fold_variant.assign(folds.size(), 0);
  out.rooms.assign(num_rooms, Distribution::Unavailable(k));
  out.times_chosen.assign(variants.size(), 0);
  std::vector<Status> status(folds.size());
  std::vector<int64_t> inner_run(folds.size(), 0);
  std::mutex mutex;
  int done = 0;
  ParallelFor(pool, folds.size(), [&](size_t f) {
    const Fold& outer = folds[f];
    std::vector<Fold> inner = InnerFolds(outer.train, group_of_room);
    if (choice.max_inner_folds > 0 &&
        static_cast<int>(inner.size()) > choice.max_inner_folds) {
      std::mt19937_64 rng(choice.seed * 1000003ull +
                          static_cast<uint64_t>(outer.group));
      std::shuffle(inner.begin(), inner.end(), rng);
      inner.resize(choice.max_inner_folds);
    }
    int best = 0;
    Measures best_ms;
    for (size_t v = 0; v < variants.size(); ++v) {
      ConfusionMatrix m(k);
      for (const Fold& in : inner) {
        auto d =
            LaserTrainPredict(variants[v], in.train, in.test, method, options);
        if (!d.ok()) {
          status[f] = d.status().WithContext("outer fold " + std::to_string(f));
          return;
        }
        for (size_t t = 0; t < in.test.size(); ++t) {
          const Distribution& x = (*d)[t];
          Status s = m.Add(variants[v].room_label[in.test[t]],
                           x.available ? x.Map() : -1);
          if (!s.ok()) {
            status[f] = s;
            return;
          }
        }
      }
      auto ms = ComputeMeasures(m);
      if (!ms.ok()) {
        status[f] = ms.status();
        return;
      }
      constexpr double kTie = 1e-9;
      const double dm = ms->msr - best_ms.msr;
      if (v == 0 || dm > kTie ||
          (std::abs(dm) <= kTie && ms->acc - best_ms.acc > kTie)) {
        best = static_cast<int>(v);
        best_ms = *ms;
      }
    }
    auto d = LaserTrainPredict(variants[best], outer.train, outer.test, method,
                               options);
    if (!d.ok()) {
      status[f] = d.status().WithContext("outer fold " + std::to_string(f));
      return;
    }
    for (size_t t = 0; t < outer.test.size(); ++t)
      out.rooms[outer.test[t]] = (*d)[t];
    out.fold_variant[f] = best;
    inner_run[f] = static_cast<int64_t>(inner.size());
    std::lock_guard<std::mutex> lock(mutex);
    if (progress) progress(++done, static_cast<int>(folds.size()));
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);
  for (size_t f = 0; f < folds.size(); ++f) {
    ++out.times_chosen[out.fold_variant[f]];
    out.inner_folds_run += inner_run[f];
  }
  return out;
}

}  // namespace roomcat::eval
