#ifndef ROOMCAT_CORE_EVAL_EXPERIMENTS_EXPERIMENT_SUPPORT_H_
#define ROOMCAT_CORE_EVAL_EXPERIMENTS_EXPERIMENT_SUPPORT_H_

// What the experiments of core/eval/experiments share: the dataset's rooms
// and folds, the LMVGs and ψ matrix of one tour length, the vision parts,
// and the report's pieces (confusion matrices, predictions.tsv, header).
// Internal to this folder: callers use run_experiment.h.

#include <chrono>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/categorize/distribution.h"
#include "core/categorize/trainer.h"
#include "core/common/categories.h"
#include "core/common/status.h"
#include "core/common/thread_pool.h"
#include "core/eval/cross_validation.h"
#include "core/eval/features.h"
#include "core/eval/folds.h"
#include "core/eval/metrics.h"
#include "core/eval/psi_cache.h"
#include "core/eval/experiments/run_experiment.h"
#include "core/learning/affinity_provider.h"
#include "core/lmvg/lmvg.h"
#include "core/lmvg/shape.h"
#include "core/sim/dataset.h"

namespace roomcat::eval {

using Clock = std::chrono::steady_clock;

// Everything the experiments share: rooms, labels, groups, folds.
struct Rooms {
  sim::Dataset dataset;
  std::vector<std::filesystem::path> dirs;
  std::vector<std::string> ids;
  std::vector<CategoryId> labels;
  std::vector<int> groups;
  std::vector<Fold> folds;
};

Result<Rooms> LoadRooms(const ExperimentOptions& args, const CategorySet& categories);

// One run's inputs, lent to each experiment.
struct ExperimentContext {
  const ExperimentOptions& args;
  const ExperimentHooks& hooks;
  const Rooms& rooms;
  const CategorySet& categories;
  const categorize::TrainerOptions& trainer;
  ThreadPool* pool;
};

// A progress reporter of the hooks, or none.
class Progress {
 public:
  Progress(const ExperimentContext& ctx, std::string label);
  void Update(double fraction, std::string_view detail = {});
  void Done(std::string_view detail = {});

 private:
  std::unique_ptr<ProgressReporter> reporter_;
};

StageProgress ProgressOf(Progress* bar);

// LMVGs of every room for one tour length, and their ψ matrix.
struct LaserSet {
  LaserFeatures features;
  std::vector<int> graph_room;
  std::vector<lmvg::Graph> graphs;
  std::unique_ptr<learning::DenseAffinityProvider> psi;
  std::vector<double> score;  // raw matching scores, same layout as ψ
  PsiMatrixReport psi_report;
  std::vector<lmvg::Shape> shapes;  // per graph (lmvg::ShapeOf)
  double seconds = 0;
};

Result<LaserSet> BuildLaserSet(const ExperimentContext& ctx, int tour_length);

// The tour length of a single-length experiment: the first --tour-lengths
// value, else the pipeline's.
int SingleTourLength(const ExperimentOptions& args, const categorize::TrainerOptions& trainer);

std::vector<int> NodeCounts(const LaserSet& set);
double Median(std::vector<double> v);

LaserData LaserDataOf(const ExperimentContext& ctx, LaserSet& set);

Result<VisionData> BuildVisionData(const ExperimentContext& ctx, std::string* extractor);

// The greedy vision dictionary's one pass over all part pairs (half a
// minute for 27 000 parts), with progress.
Result<VisionNeighbours> VisionNeighboursWithProgress(const ExperimentContext& ctx,
                                                      const VisionData& data);

// Writes a confusion matrix (markdown in `md`, SVG file) and returns its
// measures.
Result<Measures> Report(const std::vector<Distribution>& rooms,
                        const std::vector<CategoryId>& labels, const CategorySet& categories,
                        const std::filesystem::path& svg, const std::string& title,
                        std::ostringstream* md);

Status WritePredictions(
    const std::filesystem::path& path, const Rooms& rooms, const CategorySet& categories,
    const std::vector<std::pair<std::string, const std::vector<Distribution>*>>& runs);

// The report's title, dataset, folds and the laser options in force.
std::string Header(const ExperimentOptions& args, const Rooms& rooms, const std::string& title);

std::string F2(double v);
std::string Elapsed(Clock::time_point start);
// "first 5 images per room", "first image per room".
std::string FirstImages(int n);

// The experiments, one file each.
Result<ExperimentReport> RunDictionary(const ExperimentContext& ctx);
Result<ExperimentReport> RunTourLength(const ExperimentContext& ctx);
Result<ExperimentReport> RunFusion(const ExperimentContext& ctx);
Result<ExperimentReport> RunBaselines(const ExperimentContext& ctx);
Result<ExperimentReport> RunNormalization(const ExperimentContext& ctx);
Result<ExperimentReport> RunSeparability(const ExperimentContext& ctx);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_EXPERIMENTS_EXPERIMENT_SUPPORT_H_
