// Short-tour length (paper Table 2): laser MCABE for each --tour-lengths value.

#include "core/eval/experiments/experiment_support.h"

#include "core/eval/report.h"

namespace roomcat::eval {

using categorize::DictionaryMethod;

Result<ExperimentReport> RunTourLength(const ExperimentContext& ctx) {
  const auto& [args, hooks, rooms, categories, trainer, pool] = ctx;
  const auto start = Clock::now();
  std::ostringstream md;
  md << Header(args, rooms, "Short-tour length (paper Table 2), laser MCABE");
  std::vector<MeasuresRow> rows;
  std::ostringstream matrices;
  std::vector<std::vector<Distribution>> runs;
  std::vector<std::string> names;
  for (int n : args.tour_lengths) {
    auto set = BuildLaserSet(ctx, n);
    if (!set.ok()) return set.status();
    const LaserData data = LaserDataOf(ctx, *set);
    Progress bar(ctx, "MCABE folds, tours of " + std::to_string(n));
    auto run = LaserCrossValidate(
        data, rooms.folds, DictionaryMethod::kMcabe, trainer, pool,
        [&](int d, int t) { bar.Update(static_cast<double>(d) / t); });
    if (!run.ok()) return run.status();
    bar.Done();
    auto ms = Report(run->rooms, rooms.labels, categories,
                     args.out / ("tour_" + std::to_string(n) + ".svg"),
                     "Laser MCABE, tours of " + std::to_string(n) + " scans",
                     &matrices);
    if (!ms.ok()) return ms.status();
    rows.push_back({std::to_string(n), *ms,
                    std::to_string(set->graphs.size()) + " LMVGs; " +
                        F2(set->seconds) + " s LMVGs + ψ"});
    runs.push_back(std::move(run->rooms));
    names.push_back("tour_" + std::to_string(n));
  }
  md << MeasuresTable("short tour length", rows) << "\n"
     << matrices.str() << "Total " << Elapsed(start) << ".\n";
  std::vector<std::pair<std::string, const std::vector<Distribution>*>> pr;
  for (size_t i = 0; i < runs.size(); ++i) pr.emplace_back(names[i], &runs[i]);
  Status s = WritePredictions(args.out / "predictions.tsv", rooms, categories, pr);
  if (s.ok()) s = WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return s;
  return ExperimentReport{md.str()};
}

}  // namespace roomcat::eval
