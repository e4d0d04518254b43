#ifndef ROOMCAT_CORE_EVAL_EXPERIMENTS_RUN_EXPERIMENT_H_
#define ROOMCAT_CORE_EVAL_EXPERIMENTS_RUN_EXPERIMENT_H_

// RunExperiment: one experiment of `roomcat eval` over a dataset, its
// report.md, predictions.tsv and SVGs written to ExperimentOptions::out.
// One file per experiment beside this one; the CLI only parses and prints.

#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "core/common/status.h"
#include "core/eval/experiments/experiment_options.h"
#include "core/vision/feature_extractor.h"

namespace roomcat::eval {

// One long step's progress (the CLI draws a bar).
class ProgressReporter {
 public:
  virtual ~ProgressReporter() = default;
  // fraction in [0, 1]; `detail` is shown after it.
  virtual void Update(double fraction, std::string_view detail) = 0;
  virtual void Done(std::string_view detail) = 0;
};

// What the caller lends the experiments: a progress reporter per step, and
// the lookup of --vision-model's files (the CLI's, beside its binary).
struct ExperimentHooks {
  // Null: no progress shown.
  std::function<std::unique_ptr<ProgressReporter>(std::string label)> progress;
  // yolo | builtin → the vision feature options; called only by experiments
  // with vision, so a model that cannot be found fails only those.
  std::function<Result<vision::FeatureExtractorOptions>(const std::string& model)> resolve_vision_model;
};

struct ExperimentReport {
  std::string markdown;  // as written to out/report.md
};

// Validates `options` (INVALID_ARGUMENT), loads the dataset, runs the
// experiment. FAILED_PRECONDITION for Experiment::kService, which the
// client runs (it needs gRPC and a server).
Result<ExperimentReport> RunExperiment(const ExperimentOptions& options,
                                       const ExperimentHooks& hooks);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_EXPERIMENTS_RUN_EXPERIMENT_H_
