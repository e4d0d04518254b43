#ifndef ROOMCAT_CORE_EVAL_CROSS_VALIDATION_H_
#define ROOMCAT_CORE_EVAL_CROSS_VALIDATION_H_

// Cross-validated room categorization on precomputed features (SPEC §11):
// every fold selects its dictionary from the training rooms' elements only
// (through the shared ψ matrix / the shared vision parts) and categorizes the
// held-out rooms exactly as CategorizeSession would (eq. 8 + soft vote for
// laser; best-exemplar affinity → softmax(τ) → per-image → per-room vote for
// vision, SPEC §10). Nothing about a held-out room — its elements, its
// label — reaches the selection or the calibration of its fold.

#include <cstdint>
#include <functional>
#include <vector>

#include "core/categorize/distribution.h"
#include "core/categorize/recall_balance.h"
#include "core/categorize/trainer.h"
#include "core/common/status.h"
#include "core/common/thread_pool.h"
#include "core/eval/folds.h"
#include "core/learning/affinity_provider.h"
#include "core/lmvg/shape.h"
#include "core/vision/feature_extractor.h"
#include "core/vision/vision_voting.h"

namespace roomcat::eval {

using categorize::Distribution;

// ---- Laser -------------------------------------------------------------

struct LaserData {
  int num_categories = 0;
  std::vector<CategoryId> room_label;  // per room
  std::vector<int> graph_room;         // per LMVG: its room
  learning::AffinityProvider* psi =
      nullptr;  // over all LMVGs (ids = LMVG index)
  // Per-category calibration of eq. (8): μ_i divided by c_i, the mean ψ
  // between category i's training LMVGs and its exemplars (self-pairs
  // excluded; training rooms only), so a category whose members are all
  // alike does not win merely by being alike. Off = the paper's eq. (8).
  bool calibrate_per_category = false;
  // μ_i of eq. (8): the paper's mean over the exemplars, or the best one.
  categorize::LaserVote vote = categorize::LaserVote::kMean;
  // P = softmax(μ / τ) instead of eq. (8)'s μ_i / Σ μ_j, with τ fitted per
  // fold (maximum likelihood, vision::CalibrateTemperature) on the training
  // LMVGs, each scored without the exemplars of its own room: laser votes
  // then have a confidence learned the way vision's are. Off = the paper.
  bool calibrate_temperature = false;
  // Per LMVG (same order as graph_room): its shape. Non-empty = each LMVG's
  // distribution is multiplied by p(shape | c) of a categorize::ShapeModel
  // fitted per fold on the training LMVGs (naive Bayes). Empty = the paper.
  std::vector<lmvg::Shape> shape;
  // Per-category weights on each room's laser distribution (p_i ∝ w_i p_i),
  // fitted per fold on the training rooms — each scored without its own
  // room's exemplars — to maximize their mean recall
  // (categorize::FitRecallBalance).
  // Off = the paper. Not in the paper: eq. (8) favours categories whose
  // exemplars resemble everything, and Msr / Std reward equal recalls.
  bool balance_recall = false;
  // λ ≥ 0 of FitRecallBalance: the balance maximizes Msr − λ·Std of the
  // training rooms' recalls. 0 = their mean recall alone.
  double balance_std_penalty = 0;
  // Per room: its fold group (the flat under leave-one-flat-out). A training
  // LMVG scored for τ or the balance leaves out the exemplars of its whole
  // group, as its test-time counterpart never has them. Empty = each room
  // its own group.
  std::vector<int> room_group;
};

struct LaserModelStats {
  int training_lmvgs = 0;
  int exemplars = 0;
  std::vector<double> calibration;  // c_i per category (1 when off)
  double temperature = 0;           // τ when calibrate_temperature, else 0
  std::vector<double> balance;      // w_i when balance_recall, else empty
};

// Selects a dictionary from the LMVGs of `train_rooms` and returns the laser
// distribution of each of `test_rooms` (unavailable for a room without
// LMVG). Categories without a training LMVG get no exemplar (μ = 0).
Result<std::vector<Distribution>> LaserTrainPredict(
    const LaserData& data, const std::vector<int>& train_rooms,
    const std::vector<int>& test_rooms, categorize::DictionaryMethod method,
    const categorize::TrainerOptions& options,
    LaserModelStats* stats = nullptr);

// ---- Vision ------------------------------------------------------------

struct VisionData {
  int num_categories = 0;
  std::vector<CategoryId> room_label;  // per room
  // Parts of all rooms' images stacked, with their room and image.
  vision::FeatureMatrix parts;
  std::vector<int> part_room;
  std::vector<int> part_image;  // global image index
  std::vector<int> image_room;  // per global image
};

// Greedy vision dictionary (all training parts), exact for any fold that
// holds out whole groups: for every part and category the two best
// affinities (−Euclidean distance, paper §6) to parts of OTHER groups, from
// two different groups. A fold that holds out group t then finds each
// part's best training exemplar as the first of the two not in t — one
// pass over all pairs instead of one per fold.
class VisionNeighbours {
 public:
  // `progress(done, total)` is called (serialised) after each block of
  // parts, `total` blocks in all.
  static Result<VisionNeighbours> Compute(
      const VisionData& data, const std::vector<int>& group_of_room,
      ThreadPool* pool, const std::function<void(int, int)>& progress = nullptr);

  // Best affinity of part i to category c among parts whose group is
  // neither i's own nor `excluded_group` (-1: none); -inf when there is none.
  float Best(int part, CategoryId c, int excluded_group) const;
  int num_parts() const { return n_; }

 private:
  int n_ = 0, k_ = 0;
  std::vector<float> value_;  // [part][category][2]
  std::vector<int> group_;    // [part][category][2], -1 = empty slot
};

// τ calibrated on the training parts of a fold that holds out
// `excluded_group` (each part scored without its own group's parts).
Result<double> VisionTemperature(
    const VisionData& data, const VisionNeighbours& nn,
    const std::vector<int>& group_of_room, int excluded_group,
    const vision::TemperatureCalibrationOptions& options = {});

// Vision distribution of `room` with the dictionary of all parts outside its
// own group and `excluded_group`; unavailable when the room has no part.
Result<Distribution> VisionPredict(const VisionData& data,
                                   const VisionNeighbours& nn, int room,
                                   int excluded_group, double temperature);

// ---- Runs --------------------------------------------------------------

// Per-room distributions of one cross-validated run (every room is tested
// exactly once), with what the folds reported.
struct CvRun {
  std::vector<Distribution> rooms;
  std::vector<double> temperature;  // vision: τ per fold
  int64_t exemplars_total = 0;      // laser: Σ over folds
  // Learned vision dictionaries (VisionDictionaryCrossValidate): Σ over
  // folds of each category's exemplars. Empty otherwise.
  std::vector<int64_t> exemplars_per_category;
  int folds = 0;
};

Result<CvRun> LaserCrossValidate(
    const LaserData& data, const std::vector<Fold>& folds,
    categorize::DictionaryMethod method,
    const categorize::TrainerOptions& options, ThreadPool* pool,
    const std::function<void(int, int)>& progress = nullptr);

Result<CvRun> VisionCrossValidate(const VisionData& data,
                                  const VisionNeighbours& nn,
                                  const std::vector<int>& group_of_room,
                                  const std::vector<Fold>& folds,
                                  ThreadPool* pool);

// Vision with a dictionary learned per fold — Affinity Propagation or
// mini-batch MCABE (SelectDictionary's vision variant, with options.ap /
// options.vision_batching) — from the fold's training parts alone. τ is
// calibrated on those parts, each scored against the exemplars of other
// groups only (as VisionTemperature does for greedy), and the held-out rooms
// are voted as VisionPredict does. Greedy needs no per-fold selection
// (VisionCrossValidate, one pass); AP and MCABE do, so this costs one
// selection per fold: folds run one after another, each selection parallel on
// `pool`; use few folds (FoldPlan k). exemplars_total = Σ over folds;
// progress(done, total) after each fold.
Result<CvRun> VisionDictionaryCrossValidate(
    const VisionData& data, const std::vector<int>& group_of_room,
    const std::vector<Fold>& folds, categorize::DictionaryMethod method,
    const categorize::TrainerOptions& options, ThreadPool* pool,
    const std::function<void(int, int)>& progress = nullptr);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_CROSS_VALIDATION_H_
