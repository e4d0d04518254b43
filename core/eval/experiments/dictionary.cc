// Dictionary selection (paper Tables 3, 5): the laser dictionaries of
// --methods and the vision dictionaries of --vision-methods, per fold.

#include "core/eval/experiments/experiment_support.h"

#include "core/eval/report.h"

namespace roomcat::eval {

using categorize::DictionaryMethod;

Result<ExperimentReport> RunDictionary(const ExperimentContext& ctx) {
  const auto& [args, hooks, rooms, categories, trainer, pool] = ctx;
  const auto start = Clock::now();
  auto set = BuildLaserSet(ctx, trainer.runtime.pipeline.local_map.scans_per_map);
  if (!set.ok()) return set.status();
  const LaserData data = LaserDataOf(ctx, *set);
  std::ostringstream md;
  md << Header(args, rooms,
               "Dictionary selection: greedy / AP / MCABE (paper Tables 3, 5)")
     << set->graphs.size() << " LMVGs (tours of "
     << trainer.runtime.pipeline.local_map.scans_per_map << " scans), "
     << set->psi_report.pairs << " ψ pairs (" << set->psi_report.computed
     << " computed now), "
     << "LMVGs + ψ " << F2(set->seconds) << " s.\n\n## Laser\n\n";
  std::vector<MeasuresRow> rows;
  std::vector<std::vector<Distribution>> runs;
  std::vector<std::string> names;
  for (DictionaryMethod method : args.methods) {
    const auto t = Clock::now();
    Progress bar(ctx, std::string("laser ") +
                    categorize::DictionaryMethodName(method) + " folds");
    auto run = LaserCrossValidate(
        data, rooms.folds, method, trainer, pool, [&](int d, int n) {
          bar.Update(static_cast<double>(d) / n,
                     std::to_string(d) + "/" + std::to_string(n));
        });
    if (!run.ok()) return run.status();
    bar.Done();
    const std::string name = categorize::DictionaryMethodName(method);
    auto ms =
        Report(run->rooms, rooms.labels, categories,
               args.out / ("laser_" + name + ".svg"), "Laser, " + name, &md);
    if (!ms.ok()) return ms.status();
    rows.push_back({"laser " + name, *ms,
                    F2(static_cast<double>(run->exemplars_total) / run->folds) +
                        " exemplars per fold; " + Elapsed(t)});
    runs.push_back(std::move(run->rooms));
    names.push_back("laser_" + name);
  }
  if (args.vision) {
    std::string extractor;
    auto vdata =
        BuildVisionData(ctx, &extractor);
    if (!vdata.ok()) return vdata.status();
    md << "## Vision (" << extractor << ", " << FirstImages(args.max_images) << ", "
       << vdata->parts.rows() << " parts)\n\n";
    for (DictionaryMethod method : args.vision_methods) {
      const std::string name = categorize::DictionaryMethodName(method);
      const auto t = Clock::now();
      Result<CvRun> run = InternalError("not run");
      std::string learned;
      if (method == DictionaryMethod::kGreedy) {
        auto nn = VisionNeighboursWithProgress(ctx, *vdata);
        if (!nn.ok()) return nn.status();
        run = VisionCrossValidate(*vdata, *nn, rooms.groups, rooms.folds,
                                        pool);
        learned = "all training parts";
      } else {
        Progress bar(ctx, "vision " + name + " folds");
        run = VisionDictionaryCrossValidate(
            *vdata, rooms.groups, rooms.folds, method, trainer, pool,
            [&](int d, int n) {
              bar.Update(static_cast<double>(d) / n,
                         std::to_string(d) + "/" + std::to_string(n));
            });
        if (run.ok()) {
          bar.Done();
          learned = F2(static_cast<double>(run->exemplars_total) / run->folds) +
                    " exemplars per fold";
          if (method == DictionaryMethod::kMcabe)
            learned += ", batches of " + std::to_string(trainer.vision_batching.batch_size);
        }
      }
      if (!run.ok()) return run.status();
      md << "### Vision, " << name << " (" << learned << ")\n\n";
      if (!run->exemplars_per_category.empty()) {
        md << "Exemplars per fold by category:";
        for (int c = 0; c < categories.size(); ++c) {
          md << (c ? ", " : " ") << categories.abbrev(c) << " "
             << F2(static_cast<double>(run->exemplars_per_category[c]) / run->folds);
        }
        md << ".\n\n";
      }
      auto ms = Report(run->rooms, rooms.labels, categories,
                       args.out / ("vision_" + name + ".svg"),
                       "Vision, " + name + " (" + extractor + ")", &md);
      if (!ms.ok()) return ms.status();
      rows.push_back({"vision " + name, *ms,
                      learned + "; " + std::to_string(vdata->parts.rows()) +
                          " parts; " + Elapsed(t)});
      runs.push_back(std::move(run->rooms));
      names.push_back("vision_" + name);
    }
  }
  md << "## Summary\n\n"
     << MeasuresTable("configuration", rows) << "\nTotal "
     << Elapsed(start) << ".\n";
  std::vector<std::pair<std::string, const std::vector<Distribution>*>> pr;
  for (size_t i = 0; i < runs.size(); ++i) pr.emplace_back(names[i], &runs[i]);
  Status s =
      WritePredictions(args.out / "predictions.tsv", rooms, categories, pr);
  if (s.ok()) s = WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return s;
  return ExperimentReport{md.str()};
}

}  // namespace roomcat::eval
