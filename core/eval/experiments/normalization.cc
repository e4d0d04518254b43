// ψ normalisation and the eq. (8) calibration (issue 8): every variant on
// the test rooms, the a-priori one, and the one chosen per fold by inner CV.

#include "core/eval/experiments/experiment_support.h"

#include <algorithm>
#include <cmath>

#include "core/eval/laser_variants.h"
#include "core/eval/report.h"

namespace roomcat::eval {

using categorize::DictionaryMethod;

Result<ExperimentReport> RunNormalization(const ExperimentContext& ctx) {
  const auto& [args, hooks, rooms, categories, trainer, pool] = ctx;
  const auto start = Clock::now();
  // Variants (default: every normalisation, without then with the
  // calibration); inner-CV ties go to the first listed, so the paper's
  // (product, uncalibrated, mean vote) comes first by default.
  std::vector<LaserVariant> variants = args.variants;
  if (variants.empty()) {
    for (bool cal : {false, true}) {
      for (auto norm : {matching::PsiNormalization::kProduct,
                        matching::PsiNormalization::kMinSquared}) {
        variants.push_back({norm, cal});
      }
    }
  }
  int a_priori = -1;
  std::string names_list;
  for (size_t v = 0; v < variants.size(); ++v) {
    if (variants[v].Name() == args.a_priori_variant)
      a_priori = static_cast<int>(v);
    names_list += (v ? ", " : "") + variants[v].Name();
  }
  if (a_priori < 0) {
    return InvalidArgumentError("--a-priori-variant must be one of " +
                                     names_list + "; got '" +
                                     args.a_priori_variant + "'");
  }
  const int tour = SingleTourLength(args, trainer);
  auto set = BuildLaserSet(ctx, tour);
  if (!set.ok()) return set.status();
  const int n = static_cast<int>(set->graphs.size());
  const std::vector<int> nodes = NodeCounts(*set);
  std::vector<std::unique_ptr<learning::DenseAffinityProvider>> providers;
  std::vector<LaserData> data;
  double max_product_diff = 0;
  for (const auto& v : variants) {
    auto m = NormalizedPsi(set->score, nodes, v.normalization);
    if (!m.ok()) return m.status();
    if (v.normalization == matching::PsiNormalization::kProduct) {
      // Sanity: the cached ψ is the product normalisation of the score.
      std::vector<double> row(n);
      std::vector<learning::ElementId> ids(n);
      for (int j = 0; j < n; ++j) ids[j] = j;
      for (int i = 0; i < n; ++i) {
        Status s = set->psi->Affinities(i, ids, row);
        if (!s.ok()) return s;
        for (int j = 0; j < n; ++j)
          max_product_diff = std::max(
              max_product_diff, std::abs(row[j] - (*m)[size_t(i) * n + j]));
      }
    }
    auto p = learning::DenseAffinityProvider::Create(n, std::move(*m));
    if (!p.ok()) return p.status();
    LaserData d = LaserDataOf(ctx, *set);
    d.psi = p->get();
    d.calibrate_per_category = v.calibrate;
    d.vote = v.vote;
    providers.push_back(std::move(*p));
    data.push_back(d);
  }

  std::ostringstream md;
  md << Header(args, rooms,
               "ψ normalisation and eq. (8) calibration, laser MCABE")
     << n << " LMVGs (tours of " << tour << " scans), " << set->psi_report.pairs
     << " ψ pairs (" << set->psi_report.computed << " computed now), LMVGs + ψ "
     << F2(set->seconds)
     << " s. Every variant is derived from the cached raw scores "
        "x*ᵀ M x* (no graph matched again); the cached ψ differs from the "
        "product normalisation of the score by at most "
     << max_product_diff << ".\n\n"
     << "Variants: product = s/(|G1||G2|) (paper eq. 5), min = "
        "s/min(|G1|,|G2|)²; +cal = μ_i of eq. (8) divided by the mean "
        "within-category "
        "training ψ of category i; +best = μ_i is the best ψ to category i's "
        "exemplars instead of the mean (eq. 8).\n\n";
  std::vector<MeasuresRow> sweep_rows;
  std::vector<std::vector<Distribution>> runs;
  std::vector<std::string> names;
  std::ostringstream matrices;
  for (size_t v = 0; v < variants.size(); ++v) {
    const auto t = Clock::now();
    Progress bar(ctx, "MCABE folds, " + variants[v].Name());
    auto run = LaserCrossValidate(
        data[v], rooms.folds, DictionaryMethod::kMcabe, trainer, pool,
        [&](int d, int tot) { bar.Update(static_cast<double>(d) / tot); });
    if (!run.ok()) return run.status();
    bar.Done();
    double map = 0;
    for (const auto& d : run->rooms) {
      if (d.available) map += d.p[d.Map()];
    }
    map /= static_cast<double>(run->rooms.size());
    auto ms = Report(run->rooms, rooms.labels, categories,
                     args.out / ("laser_" + variants[v].Name() + ".svg"),
                     "Laser MCABE, ψ " + variants[v].Name(), &matrices);
    if (!ms.ok()) return ms.status();
    sweep_rows.push_back(
        {variants[v].Name(), *ms,
         F2(static_cast<double>(run->exemplars_total) / run->folds) +
             " exemplars per fold; mean MAP probability " + F2(map) + "; " +
             Elapsed(t)});
    runs.push_back(std::move(run->rooms));
    names.push_back("laser_" + variants[v].Name());
  }

  const auto t = Clock::now();
  VariantChoiceOptions vo;
  vo.max_inner_folds = args.inner_folds;
  vo.seed = args.seed;
  Progress bar(ctx, "inner CV over variants");
  auto chosen = CrossValidateWithInnerChoice(
      data, rooms.groups, rooms.folds, DictionaryMethod::kMcabe, trainer, vo,
      pool, [&](int d, int tot) {
        bar.Update(
            static_cast<double>(d) / tot,
            std::to_string(d) + "/" + std::to_string(tot) + " outer folds");
      });
  if (!chosen.ok()) return chosen.status();
  bar.Done();
  std::ostringstream honest;
  auto inner_ms = Report(
      chosen->rooms, rooms.labels, categories, args.out / "laser_inner_cv.svg",
      "Laser MCABE, variant chosen per fold by inner CV", &honest);
  if (!inner_ms.ok()) return inner_ms.status();
  std::string counts;
  for (size_t v = 0; v < variants.size(); ++v) {
    if (chosen->times_chosen[v] == 0) continue;
    if (!counts.empty()) counts += ", ";
    counts +=
        variants[v].Name() + " " + std::to_string(chosen->times_chosen[v]);
  }
  std::vector<MeasuresRow> honest_rows = {
      {"a priori: " + variants[a_priori].Name(), sweep_rows[a_priori].measures,
       "fixed before the run"},
      {"inner CV", *inner_ms,
       "chosen (folds): " + counts + "; " +
           std::to_string(chosen->inner_folds_run) + " inner folds; " +
           Elapsed(t)},
  };
  runs.push_back(chosen->rooms);
  names.push_back("laser_inner_cv");
  md << "## Honest figures\n\n"
     << MeasuresTable("choice", honest_rows) << "\n"
     << honest.str() << "## Every variant (a sweep scored on the test rooms: "
     << "not a selection protocol)\n\n"
     << MeasuresTable("variant", sweep_rows) << "\n"
     << matrices.str() << "Total " << Elapsed(start) << ".\n";
  std::vector<std::pair<std::string, const std::vector<Distribution>*>> pr;
  for (size_t i = 0; i < runs.size(); ++i) pr.emplace_back(names[i], &runs[i]);
  Status s =
      WritePredictions(args.out / "predictions.tsv", rooms, categories, pr);
  if (s.ok()) s = WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return s;
  return ExperimentReport{md.str()};
}

}  // namespace roomcat::eval
