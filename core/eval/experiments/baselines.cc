// The laser-only baselines of paper Table 4: Mozos-style AdaBoost and HoC +
// linear SVM, trained per fold on the rooms' scans.

#include "core/eval/experiments/experiment_support.h"

#if ROOMCAT_EVAL_BASELINES
#include "core/baselines/room_classifier.h"
#endif
#include "core/eval/report.h"

namespace roomcat::eval {

using categorize::DictionaryMethod;

Result<ExperimentReport> RunBaselines(const ExperimentContext& ctx) {
  const auto& [args, hooks, rooms, categories, trainer, pool] = ctx;
#if ROOMCAT_EVAL_BASELINES
  const auto start = Clock::now();
  std::vector<sim::DatasetRoom> loaded;
  {
    Progress bar(ctx, "loading rooms");
    for (size_t r = 0; r < rooms.dirs.size(); ++r) {
      auto room = sim::LoadRoom(
          rooms.dirs[r],
          {.images = false, .ground_truth = false, .laser = true});
      if (!room.ok()) return room.status();
      loaded.push_back(std::move(*room));
      bar.Update(static_cast<double>(r + 1) / rooms.dirs.size());
    }
    bar.Done();
  }
  std::ostringstream md;
  md << Header(args, rooms, "Baselines (paper Table 4)");
  std::vector<MeasuresRow> rows;
  const std::vector<std::string> names = {"mozos-adaboost", "hoc-svm"};
  std::vector<std::vector<Distribution>> outs(
      names.size(), std::vector<Distribution>(
                        rooms.ids.size(),
                        Distribution::Unavailable(categories.size())));
  for (size_t b = 0; b < names.size(); ++b) {
    const std::string& name = names[b];
    std::vector<Distribution>& out = outs[b];
    const auto t = Clock::now();
    Progress bar(ctx, name + " folds");
    for (size_t f = 0; f < rooms.folds.size(); ++f) {
      auto clf = baselines::MakeBaseline(name);
      if (!clf.ok()) return clf.status();
      std::vector<categorize::TrainingRoom> train;
      for (int r : rooms.folds[f].train)
        train.push_back({&loaded[r].session, rooms.labels[r]});
      Status s = (*clf)->Train(train, categories, pool);
      if (!s.ok())
        return s.WithContext(name + " fold " + std::to_string(f));
      for (int r : rooms.folds[f].test) {
        auto p = (*clf)->Predict(loaded[r].session);
        if (!p.ok())
          return p.status().WithContext(name + " room " + rooms.ids[r]);
        out[r] = Distribution{*p, true};
      }
      bar.Update(static_cast<double>(f + 1) / rooms.folds.size());
    }
    bar.Done();
    auto ms = Report(out, rooms.labels, categories,
                     args.out / ("baseline_" + name + ".svg"), name, &md);
    if (!ms.ok()) return ms.status();
    rows.push_back({name, *ms, Elapsed(t)});
  }
  std::vector<std::pair<std::string, const std::vector<Distribution>*>> pr;
  for (size_t b = 0; b < names.size(); ++b) pr.push_back({names[b], &outs[b]});
  Status s =
      WritePredictions(args.out / "predictions.tsv", rooms, categories, pr);
  if (!s.ok()) return s;
  md << "## Summary\n\n"
     << MeasuresTable("baseline", rows) << "\nTotal " << Elapsed(start)
     << ".\n";
  s = WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return s;
  return ExperimentReport{md.str()};
#else
  (void)args;
  (void)rooms;
  (void)categories;
  (void)pool;
  return FailedPreconditionError(
      "baselines not built: this roomcat was built without core/baselines "
      "(target roomcat_core_baselines); rebuild once it exists");
#endif
}

}  // namespace roomcat::eval
