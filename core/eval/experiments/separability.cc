#include "core/eval/experiments/experiment_support.h"

#include <algorithm>
#include <cmath>

#include "core/eval/report.h"
#include "core/eval/separability.h"

namespace roomcat::eval {

using categorize::DictionaryMethod;

// The laser features without dictionary or vote (issue 8): is a category
// already inseparable under ψ, or is it lost by the dictionary and eq. (8)?
Result<ExperimentReport> RunSeparability(const ExperimentContext& ctx) {
  const auto& [args, hooks, rooms, categories, trainer, pool] = ctx;
  const auto start = Clock::now();
  const int k = categories.size();
  const int tour = SingleTourLength(args, trainer);
  auto set = BuildLaserSet(ctx, tour);
  if (!set.ok()) return set.status();
  const int n = static_cast<int>(set->graphs.size());
  const std::vector<int> nodes = NodeCounts(*set);
  GraphSimilarity by_psi;
  by_psi.num_categories = k;
  by_psi.room_label = rooms.labels;
  by_psi.graph_room = set->graph_room;
  by_psi.similarity.assign(set->psi->row(0), set->psi->row(0) + size_t(n) * n);
  const std::vector<lmvg::Shape>& shapes = set->shapes;
  GraphSimilarity by_size = by_psi;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      by_size.similarity[size_t(i) * n + j] = -std::abs(nodes[i] - nodes[j]);
  }

  std::ostringstream md;
  md << Header(args, rooms, "Separability of the laser features (diagnostic)")
     << n << " LMVGs (tours of " << tour << " scans), " << set->psi_report.pairs
     << " ψ pairs (" << set->psi_report.computed << " computed now), LMVGs + ψ "
     << F2(set->seconds)
     << " s. No dictionary and no eq. (8) vote: the figures below say how "
        "far apart the categories are under ψ itself.\n\n";
  // LMVG sizes per category.
  md << "## LMVG nodes per category\n\n| category | LMVGs | median nodes | "
        "min | max |\n|---|---|---|---|---|\n";
  for (int c = 0; c < k; ++c) {
    std::vector<int> v;
    for (int g = 0; g < n; ++g)
      if (rooms.labels[set->graph_room[g]] == c) v.push_back(nodes[g]);
    std::sort(v.begin(), v.end());
    md << "| " << categories.abbrev(c) << " | " << v.size() << " | ";
    if (v.empty()) {
      md << "– | – | – |\n";
      continue;
    }
    const double median = v.size() % 2 ? v[v.size() / 2]
                                       : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    md << median << " | " << v.front() << " | " << v.back() << " |\n";
  }
  // LMVG shapes per category.
  md << "\n## LMVG shape per category\n\nSpread (standard deviation, m) of "
        "the wall points along the local map's principal axes; median over "
        "the category's LMVGs.\n\n| category | major | minor | major / minor "
        "|\n|---|---|---|---|\n";
  for (int c = 0; c < k; ++c) {
    std::vector<double> major, minor, ratio;
    for (int g = 0; g < n; ++g) {
      if (rooms.labels[set->graph_room[g]] != c) continue;
      major.push_back(shapes[g].major);
      minor.push_back(shapes[g].minor);
      ratio.push_back(shapes[g].major / shapes[g].minor);
    }
    md << "| " << categories.abbrev(c) << " | ";
    if (major.empty()) {
      md << "– | – | – |\n";
      continue;
    }
    md << F2(Median(major)) << " | " << F2(Median(minor)) << " | "
       << F2(Median(ratio)) << " |\n";
  }
  auto mean = MeanCategorySimilarity(by_psi, rooms.groups);
  if (!mean.ok()) return mean.status();
  md << "\n## Mean ψ between categories\n\nRow = category of one LMVG, "
        "column = category of the other; pairs of LMVGs from the same "
     << (args.folds.k == 0 ? FoldSchemeName(args.folds.scheme) : "fold")
     << " excluded; the row's largest value in bold. A category whose row "
        "maximum is not on the diagonal is, on average, more like another "
        "category than like itself.\n\n| | ";
  for (int c = 0; c < k; ++c) md << categories.abbrev(c) << " | ";
  md << "\n|---|";
  for (int c = 0; c < k; ++c) md << "---|";
  md << "\n";
  for (int c = 0; c < k; ++c) {
    int best = -1;
    for (int d = 0; d < k; ++d) {
      const double v = (*mean)[size_t(c) * k + d];
      if (!std::isnan(v) && (best < 0 || v > (*mean)[size_t(c) * k + best]))
        best = d;
    }
    md << "| **" << categories.abbrev(c) << "** | ";
    for (int d = 0; d < k; ++d) {
      const double v = (*mean)[size_t(c) * k + d];
      std::ostringstream cell;
      cell.precision(4);
      if (std::isnan(v)) {
        cell << "–";
      } else {
        cell << std::fixed << v;
      }
      md << (d == best ? "**" + cell.str() + "**" : cell.str()) << " | ";
    }
    md << "\n";
  }
  md << "\n## Cross-validated 1-nearest neighbour\n\nEach held-out LMVG takes "
        "the label of its most similar LMVG in the fold's training rooms; the "
        "room votes over its LMVGs.\n\n";
  std::vector<MeasuresRow> rows;
  std::vector<std::vector<Distribution>> runs;
  const std::vector<std::pair<std::string, const GraphSimilarity*>> rules =
      {{"nn_psi", &by_psi}, {"nn_size", &by_size}};
  for (const auto& [name, data] : rules) {
    const auto t = Clock::now();
    auto run = NearestNeighbourCrossValidate(*data, rooms.folds);
    if (!run.ok()) return run.status();
    const std::string title = name == "nn_psi"
                                  ? "1-NN on ψ"
                                  : "1-NN on LMVG node count alone";
    auto ms = Report(*run, rooms.labels, categories, args.out / (name + ".svg"),
                     title, &md);
    if (!ms.ok()) return ms.status();
    rows.push_back({title, *ms, Elapsed(t)});
    runs.push_back(std::move(*run));
  }
  {
    const auto t = Clock::now();
    auto run = ShapeOnlyCrossValidate(shapes, set->graph_room,
                                            rooms.labels, k, rooms.folds);
    if (!run.ok()) return run.status();
    md << "## Shape alone\n\nEach held-out LMVG gets P(c) ∝ p(shape | c), "
          "the shape model fitted on the fold's training LMVGs; the room "
          "votes over its LMVGs.\n\n";
    const std::string title = "shape alone (Gaussian per category)";
    auto ms = Report(*run, rooms.labels, categories,
                     args.out / "shape_only.svg", title, &md);
    if (!ms.ok()) return ms.status();
    rows.push_back({title, *ms, Elapsed(t)});
    runs.push_back(std::move(*run));
  }
  md << "## MCABE dictionary: eq. (8) mean vote and best-exemplar vote, "
        "without and with the shape term\n\n"
        "The same MCABE dictionary per fold; μ_i is the mean ψ to category "
        "i's exemplars (the paper's eq. 8) or the largest one (as the vision "
        "vote); \"+ shape\" multiplies each LMVG's distribution by p(shape | "
        "c) (naive Bayes)"
     << (args.laser_temperature ? "; P = softmax(μ/τ), τ fitted per fold" : "")
     << ".\n\n";
  for (const bool with_shape : {false, true})
  for (categorize::LaserVote vote :
       {categorize::LaserVote::kMean, categorize::LaserVote::kBest}) {
    const auto t = Clock::now();
    LaserData data = LaserDataOf(ctx, *set);
    data.vote = vote;
    data.shape = with_shape ? shapes : std::vector<lmvg::Shape>{};
    const std::string name = std::string("mcabe_") +
                             categorize::LaserVoteName(vote) +
                             (with_shape ? "_shape" : "");
    Progress bar(ctx, "MCABE folds, " + std::string(categorize::LaserVoteName(vote)) +
                    " vote" + (with_shape ? " + shape" : ""));
    auto run = LaserCrossValidate(
        data, rooms.folds, DictionaryMethod::kMcabe, trainer, pool,
        [&](int d, int tot) { bar.Update(static_cast<double>(d) / tot); });
    if (!run.ok()) return run.status();
    bar.Done();
    const std::string title =
        std::string("MCABE, ") + categorize::LaserVoteName(vote) + " vote" +
        (args.laser_temperature ? " + τ" : "") +
        (with_shape ? " + shape"
                    : (vote == categorize::LaserVote::kMean &&
                               !args.laser_temperature
                           ? " (paper)"
                           : ""));
    auto ms = Report(run->rooms, rooms.labels, categories,
                     args.out / (name + ".svg"), title, &md);
    if (!ms.ok()) return ms.status();
    rows.push_back({title, *ms,
                    F2(static_cast<double>(run->exemplars_total) / run->folds) +
                        " exemplars per fold; " + Elapsed(t)});
    runs.push_back(std::move(run->rooms));
  }
  md << "## Summary\n\n"
     << MeasuresTable("rule", rows) << "\nTotal " << Elapsed(start)
     << ".\n";
  Status s = WritePredictions(args.out / "predictions.tsv", rooms, categories,
                              {{"nn_psi", &runs[0]},
                               {"nn_size", &runs[1]},
                               {"shape_only", &runs[2]},
                               {"mcabe_mean", &runs[3]},
                               {"mcabe_best", &runs[4]},
                               {"mcabe_mean_shape", &runs[5]},
                               {"mcabe_best_shape", &runs[6]}});
  if (s.ok()) s = WriteTextFile(args.out / "report.md", md.str());
  if (!s.ok()) return s;
  return ExperimentReport{md.str()};
}

}  // namespace roomcat::eval
