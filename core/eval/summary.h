#ifndef ROOMCAT_CORE_EVAL_SUMMARY_H_
#define ROOMCAT_CORE_EVAL_SUMMARY_H_

// Figures over several dataset draws (`roomcat eval summarize`, issue 8).
//
// One 123-room draw decides little: its bootstrap interval is ±7–10 Msr
// points, and two draws of the same preset can rank two methods either way.
// The dictionary, tour-length, fusion, baselines, normalization and
// separability experiments of `roomcat eval` write the per-room answers of
// each configuration to predictions.tsv; this reads those files back, one or more
// report directories per draw, and gives each configuration's Msr / Acc /
// Std per draw, their mean and standard deviation over the draws, and the
// confusion matrix of all draws' rooms pooled.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/categories.h"
#include "core/common/status.h"
#include "core/eval/metrics.h"

namespace roomcat::eval {

// The MAP answers of one predictions.tsv (or of several joined).
struct PredictionsTable {
  std::vector<std::string> abbrevs;  // the category columns, in file order
  std::vector<std::string> rooms;
  std::vector<CategoryId> truth;  // index into abbrevs
  std::vector<std::string> runs;  // configuration names, in column order
  std::vector<std::vector<CategoryId>> answers;  // [run][room]; -1 = none
};

// Parses the text of a predictions.tsv: "room  flat_group  truth", then per
// run "<run>_map" and one "<run>_<abbrev>" column per category. `source`
// names the file in errors, which give the line and column.
Result<PredictionsTable> ParsePredictions(std::string_view text,
                                          const std::string& source);
// `path` is a predictions.tsv or a report directory holding one.
Result<PredictionsTable> ReadPredictions(const std::filesystem::path& path);

// The report directories of one draw, joined: every table must hold the
// same rooms with the same truths and categories. Runs are renamed
// "<label>/<run>", label = the report directory's name.
struct LabelledTable {
  std::string label;
  PredictionsTable table;
};
Result<PredictionsTable> JoinReports(const std::vector<LabelledTable>& reports);

struct Spread {
  double mean = 0;
  double sd = 0;  // sample (n − 1) standard deviation; 0 for one draw
  double min = 0;
  double max = 0;
};

struct RunSummary {
  std::string run;
  std::vector<Measures> per_draw;  // in draw order
  Spread msr, acc, std;            // of the per-draw figures
  ConfusionMatrix pooled{0};       // every draw's rooms together
  Measures pooled_measures;
};

struct DrawsSummary {
  std::vector<std::string> draws;
  CategorySet categories;
  std::vector<RunSummary> runs;  // in the first draw's column order
};

// Every run must be in every draw, with the same categories: a run missing
// from a draw is an error naming both, not a mean over fewer draws.
Result<DrawsSummary> SummarizeDraws(const std::vector<LabelledTable>& draws);

// A configuration against a reference one, draw by draw (the draws are
// paired: the same rooms and folds).
struct PairedDifference {
  std::string run, reference;
  Spread msr, std;   // of run − reference, per draw
  int higher_msr = 0;  // draws where run's Msr is above the reference's
  int lower_std = 0;   // draws where run's Std is below the reference's
};
// Every other run against `reference`; NOT_FOUND names the known runs.
Result<std::vector<PairedDifference>> PairedDifferences(
    const DrawsSummary& s, const std::string& reference);

// The summary table, the per-draw table, the paired differences against
// `reference` (the first run when empty) and the pooled confusion matrices.
Result<std::string> DrawsSummaryMarkdown(const DrawsSummary& s,
                                         const std::string& reference = "");

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_SUMMARY_H_
