// Laser, vision and their linear opinion pool (paper Tables 5-7, Figs. 14,
// 15): the w sweep on the test rooms, w by inner cross-validation, and the
// inner-CV answer with a fused recall balance.

#include "core/eval/experiments/experiment_support.h"

#include <algorithm>
#include <cmath>

#include "core/categorize/fusion_calibration.h"
#include "core/categorize/recall_balance.h"
#include "core/eval/fusion_eval.h"
#include "core/eval/plots.h"
#include "core/eval/report.h"

namespace roomcat::eval {

using categorize::DictionaryMethod;

Result<ExperimentReport> RunFusion(const ExperimentContext& ctx) {
  const auto& [args, hooks, rooms, categories, trainer, pool] = ctx;
  const auto start = Clock::now();
  const int k = categories.size();
  auto set = BuildLaserSet(ctx, trainer.runtime.pipeline.local_map.scans_per_map);
  if (!set.ok()) return set.status();
  const LaserData ldata = LaserDataOf(ctx, *set);
  std::string extractor;
  auto vdata = BuildVisionData(ctx, &extractor);
  if (!vdata.ok()) return vdata.status();

  Progress lbar(ctx, "laser MCABE folds");
  auto laser = LaserCrossValidate(
      ldata, rooms.folds, DictionaryMethod::kMcabe, trainer, pool,
      [&](int d, int n) { lbar.Update(static_cast<double>(d) / n); });
  if (!laser.ok()) return laser.status();
  lbar.Done();
  auto nn = VisionNeighboursWithProgress(ctx, *vdata);
  if (!nn.ok()) return nn.status();
  auto vision =
      VisionCrossValidate(*vdata, *nn, rooms.groups, rooms.folds, pool);
  if (!vision.ok()) return vision.status();

  std::vector<int> all(rooms.ids.size());
  for (size_t r = 0; r < all.size(); ++r) all[r] = static_cast<int>(r);
  FusionWeightOptions wo;
  wo.seed = args.seed;
  wo.max_inner_folds = args.inner_folds;
  auto sweep = SweepWeights(laser->rooms, vision->rooms, rooms.labels,
                                  all, k, wo.step);
  if (!sweep.ok()) return sweep.status();
  // w picked on the test rooms (the paper's protocol), by training's rule.
  auto best_on_test = categorize::ChooseFusionWeight(laser->rooms, vision->rooms, rooms.labels, k,
                                                     wo.step);
  if (!best_on_test.ok()) return best_on_test.status();
  const double best_w = *best_on_test;

  Progress ibar(ctx, "inner CV for w");
  auto inner = ChooseWeightsByInnerCv(
      ldata, *vdata, *nn, rooms.groups, rooms.folds, vision->temperature,
      DictionaryMethod::kMcabe, trainer, wo, pool, [&](int d, int n) {
        ibar.Update(static_cast<double>(d) / n,
                    std::to_string(d) + "/" + std::to_string(n));
      });
  if (!inner.ok()) return inner.status();
  ibar.Done();

  std::vector<double> w_best(all.size(), best_w),
      w_default(all.size(), trainer.laser_weight);
  auto fused_best = FuseAll(laser->rooms, vision->rooms, w_best);
  auto fused_inner =
      FuseAll(laser->rooms, vision->rooms, inner->room_weight);
  auto fused_default = FuseAll(laser->rooms, vision->rooms, w_default);
  if (!fused_best.ok() || !fused_inner.ok() || !fused_default.ok()) {
    return !fused_best.ok()
                    ? fused_best.status()
                    : (!fused_inner.ok() ? fused_inner.status()
                                         : fused_default.status());
  }
  // The inner-CV answer reweighted by its fold's fused recall balance.
  std::vector<Distribution> fused_balanced;
  std::vector<double> mean_log_balance(k, 0.0);
  int balanced_rooms = 0;
  for (size_t r = 0; r < fused_inner->size(); ++r) {
    const std::vector<double>& b = inner->room_balance[r];
    if (b.empty()) {
      fused_balanced.push_back((*fused_inner)[r]);
      continue;
    }
    auto d = categorize::ApplyRecallBalance((*fused_inner)[r], b);
    if (!d.ok()) return d.status();
    fused_balanced.push_back(std::move(*d));
    for (int c = 0; c < k; ++c) mean_log_balance[c] += std::log(b[c]);
    ++balanced_rooms;
  }
  std::string balance_note = "honest: the fused answers' recall balance of the inner CV, per outer "
                             "fold; log w averaged over the test rooms";
  for (int c = 0; c < k; ++c) {
    balance_note += (c ? ", " : " ") + categories.abbrev(c) + " " +
                    F2(balanced_rooms ? mean_log_balance[c] / balanced_rooms : 0.0);
  }
  std::ostringstream md;
  md << Header(args, rooms,
               "Laser, vision and fusion (paper Tables 5-7, Figs. 14, 15)")
     << set->graphs.size() << " LMVGs; vision " << extractor << ", "
     << FirstImages(args.max_images) << ", " << vdata->parts.rows()
     << " parts, greedy vision dictionary (all training parts), τ calibrated "
        "per fold on the "
        "training parts (each without its own room).\n\n";
  std::vector<MeasuresRow> rows;
  auto add = [&](const std::vector<Distribution>& d, const std::string& file,
                 const std::string& title, const std::string& note) -> Status {
    RC_ASSIGN_OR_RETURN(Measures m, Report(d, rooms.labels, categories,
                                                 args.out / file, title, &md));
    rows.push_back({title, m, note});
    return Status::Ok();
  };
  double wmin = 1, wmax = 0, wmean = 0;
  for (double w : inner->fold_weight) {
    wmin = std::min(wmin, w);
    wmax = std::max(wmax, w);
    wmean += w / static_cast<double>(inner->fold_weight.size());
  }
  Status s =
      add(laser->rooms, "fusion_laser.svg", "Laser only (MCABE)", "Table 6");
  if (s.ok())
    s = add(vision->rooms, "fusion_vision.svg", "Vision only (greedy)",
            "Table 5");
  if (s.ok()) {
    s = add(
        *fused_best, "fusion_best_on_test.svg",
        "Fused, w = " + F2(best_w) + " (best on test)",
        "paper's protocol (Table 7): w picked on the test rooms — optimistic");
  }
  if (s.ok()) {
    s = add(*fused_inner, "fusion_inner_cv.svg", "Fused, w by inner CV",
            "honest: w per outer fold from " +
                std::to_string(inner->inner_folds_run) +
                " inner folds in all; w mean " + F2(wmean) + ", range " +
                F2(wmin) + "-" + F2(wmax));
  }
  if (s.ok()) {
    s = add(fused_balanced, "fusion_inner_cv_balanced.svg",
            "Fused, w by inner CV + fused recall balance", balance_note);
  }
  if (s.ok()) {
    s = add(*fused_default, "fusion_default_w.svg",
            "Fused, w = " + F2(trainer.laser_weight) + " (paper's value)",
            "fixed a priori");
  }
  if (!s.ok()) return s;
  s = WriteTextFile(
      args.out / "fusion_weight_sweep.svg",
      WeightSweepSvg(*sweep, {best_w},
                           "Fusion: Msr and Acc vs laser weight w"));
  std::vector<BoxSeries> box = {{"laser", {}}, {"vision", {}}};
  for (size_t r = 0; r < all.size(); ++r) {
    if (laser->rooms[r].available)
      box[0].values.push_back(laser->rooms[r].p[laser->rooms[r].Map()]);
    if (vision->rooms[r].available)
      box[1].values.push_back(vision->rooms[r].p[vision->rooms[r].Map()]);
  }
  if (s.ok()) {
    s = WriteTextFile(
        args.out / "confidence_boxplot.svg",
        BoxPlotSvg(box, "Confidence of the answer per test room",
                         "probability of the MAP category"));
  }
  md << "## Summary\n\n"
     << MeasuresTable("configuration", rows)
     << "\nWeight sweep: [fusion_weight_sweep.svg](fusion_weight_sweep.svg); "
        "confidences: "
        "[confidence_boxplot.svg](confidence_boxplot.svg).\n\n| w | Msr | Acc "
        "| Std |\n|---|---|---|---|\n";
  for (const auto& p : *sweep) {
    const int pct = static_cast<int>(std::lround(p.w * 100));
    if (pct % 10 == 0 || std::abs(p.w - best_w) < 1e-9 || std::abs(p.w - categorize::kPaperLaserWeight) < 1e-9) {
      md << "| " << F2(p.w) << " | " << F2(p.measures.msr) << " | "
         << F2(p.measures.acc) << " | " << F2(p.measures.std) << " |\n";
    }
  }
  md << "\nTotal " << Elapsed(start) << ".\n";
  if (s.ok()) {
    s = WritePredictions(args.out / "predictions.tsv", rooms, categories,
                         {{"laser", &laser->rooms},
                          {"vision", &vision->rooms},
                          {"fused_inner", &*fused_inner},
                          {"fused_inner_balanced", &fused_balanced}});
  }
  if (s.ok()) s = WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return s;
  return ExperimentReport{md.str()};
}

}  // namespace roomcat::eval
