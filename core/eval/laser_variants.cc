#include "core/eval/laser_variants.h"

#include <algorithm>
#include <cmath>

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
  RC_ASSIGN_OR_RETURN(
      out.inner_folds_run,
      ForEachOuterFold(
          folds, group_of_room, choice.max_inner_folds, choice.seed, pool,
          [&](size_t f, const Fold& outer, const std::vector<Fold>& inner) -> Status {
            int best = 0;
            Measures best_ms;
            for (size_t v = 0; v < variants.size(); ++v) {
              ConfusionMatrix m(k);
              for (const Fold& in : inner) {
                RC_ASSIGN_OR_RETURN(
                    std::vector<Distribution> d,
                    LaserTrainPredict(variants[v], in.train, in.test, method, options));
                for (size_t t = 0; t < in.test.size(); ++t) {
                  RC_RETURN_IF_ERROR(m.Add(variants[v].room_label[in.test[t]],
                                           d[t].available ? d[t].Map() : -1));
                }
              }
              RC_ASSIGN_OR_RETURN(Measures ms, ComputeMeasures(m));
              constexpr double kTie = 1e-9;
              const double dm = ms.msr - best_ms.msr;
              if (v == 0 || dm > kTie || (std::abs(dm) <= kTie && ms.acc - best_ms.acc > kTie)) {
                best = static_cast<int>(v);
                best_ms = ms;
              }
            }
            RC_ASSIGN_OR_RETURN(
                std::vector<Distribution> d,
                LaserTrainPredict(variants[best], outer.train, outer.test, method, options));
            for (size_t t = 0; t < outer.test.size(); ++t) out.rooms[outer.test[t]] = d[t];
            out.fold_variant[f] = best;
            return Status::Ok();
          },
          progress));
  for (size_t f = 0; f < folds.size(); ++f) ++out.times_chosen[out.fold_variant[f]];
  return out;
}

}  // namespace roomcat::eval
