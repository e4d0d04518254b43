#ifndef ROOMCAT_CORE_CATEGORIZE_TRAINER_H_
#define ROOMCAT_CORE_CATEGORIZE_TRAINER_H_

// Learning a RoomModel from labelled rooms (paper §5, §6): the laser part
// vocabulary from training scans, one LMVG per short tour, vision parts per
// image, then a category-specific dictionary per modality by MCABE (or the
// greedy / Affinity Propagation baselines), and the vision softmax
// temperature calibrated on the training parts.

#include <functional>
#include <string_view>
#include <vector>

#include "core/categorize/model.h"
#include "core/learning/affinity_propagation.h"
#include "core/learning/mcabe.h"
#include "core/learning/minibatch.h"

namespace roomcat::categorize {

enum class DictionaryMethod { kGreedy, kAffinityPropagation, kMcabe };
const char* DictionaryMethodName(DictionaryMethod m);
Result<DictionaryMethod> ParseDictionaryMethod(std::string_view name);

struct TrainerOptions {
  RuntimeOptions runtime;              // pipeline, matching, vision (as categorization uses)
  laser::VocabularyOptions vocabulary;
  int vocabulary_scan_stride = 5;      // every k-th training scan teaches the vocabulary
  // How each modality's dictionary is selected (docs/spec.md §9.1). Laser:
  // MCABE-core, as the paper. Vision: greedy (every training part an
  // exemplar, bounded by max_vision_exemplars), which scored 7.7–11.6 Msr
  // above mini-batch MCABE on every draw measured (docs/experiments/
  // 2026-12-17-vision-dictionaries-cv.md, "Vision MCABE's batch size"); kMcabe is the paper's choice.
  DictionaryMethod laser_method = DictionaryMethod::kMcabe;
  DictionaryMethod vision_method = DictionaryMethod::kGreedy;
  // Laser: MCABE-core on all LMVGs (paper §7.1.3 used one batch: LMVGs are few).
  learning::McabeOptions laser_mcabe;
  // Vision: the sequential mini-batch wrapper with the summation cost
  // (paper §6.2, §7.2); batch size bounds memory.
  learning::MiniBatchOptions vision_batching;
  learning::AffinityPropagationOptions ap;
  int max_images_per_room = 20;        // images beyond this are not used for training
  // Fusion (docs/spec.md §10.1): by default w is learned per laser rule on
  // the training rooms' answers (each without its own room's exemplars),
  // with the fused recall balance at that w. learn_laser_weight = false
  // fixes w = laser_weight for every rule (roomcat train --laser-weight);
  // laser_weight is also the w of a model without both modalities.
  bool learn_laser_weight = true;
  double laser_weight = kPaperLaserWeight;
  // λ of the laser recall balance: its weights maximize the training rooms'
  // Msr − λ·Std instead of their Msr (FitRecallBalance). 0 = Msr alone; at
  // most kMaxStdPenalty (beyond it the fit is "equal recalls at any cost").
  // Default 2: the E configuration of tests/eval/RESULTS.md
  // (docs/experiments/2026-12-17-std-penalty.md), pre-registered and judged on 15 draws.
  double laser_balance_std_penalty = 2;
  static constexpr double kMaxStdPenalty = 100;
  // Most exemplars a modality's dictionary may hold. MCABE, incremental
  // (UpdateModel): beyond it another mini-batch epoch compresses the stacked
  // exemplars (paper §5.2 online mode). Greedy, from scratch or
  // incremental: beyond it a seeded subsample keeps each category's share
  // (docs/spec.md §9.1).
  int max_laser_exemplars = 400;
  int max_vision_exemplars = kDefaultMaxVisionExemplars;
  // 40 000 yolo parts (224 floats each) are about 36 MB: room for every part
  // of ~170 training rooms at 5 photos each.
  static constexpr int kDefaultMaxVisionExemplars = 40000;
  Status Validate() const;

  TrainerOptions();
};

struct TrainingReport {
  int rooms = 0;
  int lmvgs = 0;
  int laser_exemplars = 0;
  int images = 0;
  int vision_parts = 0;
  int vision_exemplars = 0;
  double temperature = 0;  // vision τ
  double laser_temperature_mean = 0;  // laser τ of the mean / best vote
  double laser_temperature_best = 0;
  std::vector<int> lmvgs_per_category;
  // UpdateModel: `rooms`, `lmvgs`, `images` and `vision_parts` count the new
  // rooms only; the exemplar counts are the whole updated dictionary.
  bool incremental = false;
  int laser_compression_epochs = 0;
  int vision_compression_epochs = 0;
  // TrainModel: the fusion learned per laser rule (also in the model).
  std::vector<FusionCalibration> fusion;
};

struct TrainingRoom {
  const sensor::RoomSession* session = nullptr;
  CategoryId category = 0;
};

// (stage, fraction done of the whole job in [0, 1])
using TrainingProgress = std::function<void(std::string_view, double)>;
// Polled between rooms, images and pairs; true stops the run with CANCELLED
// (a cancelled call, a server shutting down). Must be cheap and thread-safe.
using TrainingCancelled = std::function<bool()>;

// The dictionary-selection step of TrainModel on its own, for callers that
// already hold the elements' affinities (cross-validation over a cached ψ
// matrix, SPEC §11): `elements` may be any subset of the provider's ids;
// returns the chosen exemplar ids per category. `vision` picks the vision
// variant of the method (mini-batch MCABE with the summation cost).
Result<learning::CategoryMembers> SelectDictionary(DictionaryMethod method,
                                                   learning::AffinityProvider& psi,
                                                   const learning::CategoryMembers& elements,
                                                   const TrainerOptions& options, bool vision,
                                                   ThreadPool* pool);

// The laser temperature of each of `votes` (P = softmax(μ/τ) instead of
// eq. (8)'s μ_i / Σ μ_j; RuntimeOptions::laser_temperature). Every element of
// `scored` (ids of `psi`, true categories in `labels`) gets μ per category
// over that category's exemplars (`exemplars[c]`, ids of `psi`) that do not
// come from its own room — room_of(id) equal to its own; -1 never matches —
// so its own copy cannot make τ look perfect; μ_c is divided by `scale[c]`
// when `scale` is given (the eval's per-category calibration). τ maximizes
// the likelihood of the true categories (vision::CalibrateTemperature). One
// pass over ψ serves every vote. Used by TrainModel / UpdateModel and by the
// evaluation's per-fold τ alike.
Result<std::vector<double>> CalibrateLaserTemperature(
    learning::AffinityProvider& psi, const std::vector<learning::ElementId>& scored,
    const std::vector<CategoryId>& labels,
    const std::vector<std::vector<learning::ElementId>>& exemplars,
    const std::function<int(learning::ElementId)>& room_of, const std::vector<LaserVote>& votes,
    const std::vector<double>& scale = {});

// A laser vote rule of the runtime: the vote, and the τ of softmax(μ/τ)
// (0: eq. (8)'s μ_i / Σ μ_j).
struct LaserRule {
  LaserVote vote = LaserVote::kMean;
  double temperature = 0;
};

// The recall balance (FitRecallBalance) of each rule, fitted on the laser
// distributions of the training rooms of `scored`: a room's distribution is
// the soft vote of its scored LMVGs, each voting as ModelRuntime::LaserVote
// would but with the exemplars of other rooms only (room_of, as for τ; -1,
// no room, only for exemplars). A room whose own category has no exemplar
// outside it is left out: no weight could recall it. One pass over ψ serves
// every rule. `std_penalty`: λ of FitRecallBalance.
Result<std::vector<std::vector<double>>> FitLaserRecallBalances(
    learning::AffinityProvider& psi, const std::vector<learning::ElementId>& scored,
    const std::vector<CategoryId>& labels,
    const std::vector<std::vector<learning::ElementId>>& exemplars,
    const std::function<int(learning::ElementId)>& room_of, const std::vector<LaserRule>& rules,
    double std_penalty = 0.0);

Result<RoomModel> TrainModel(const std::vector<TrainingRoom>& rooms,
                             const CategorySet& categories, const TrainerOptions& options,
                             ThreadPool* pool, const TrainingProgress& progress = nullptr,
                             TrainingReport* report = nullptr,
                             const TrainingCancelled& cancelled = nullptr);

// Incremental training (SPEC §9 online mode, §12 retraining): learns
// `new_rooms` on top of `current` without relearning what it already holds.
// Per modality, the new rooms' parts go through MCABE-core, their exemplars
// are stacked onto the current exemplars, and another mini-batch epoch runs
// over the stack while it exceeds max_laser_exemplars / max_vision_exemplars.
// The current vocabulary is kept (its exemplar LMVGs were built on it; new
// LMVGs must be comparable), as are the feature extractor and the fusion
// weight; τ (vision's, and the laser's of both votes) is recalibrated on the
// new parts / LMVGs when they cover every category (the old ones are not
// kept), else the current τ is kept. A batch of some
// categories only gives MCABE-core no other category to discriminate from
// (eq. 7), so it keeps most of its parts; the size limit's compression epoch,
// over every category, is what prunes them (paper §5.2).
// `training_sessions` becomes the union. Greedy stacks everything; Affinity
// Propagation has no incremental form (FAILED_PRECONDITION), nor does an
// empty current model. A category without exemplars before and after keeps
// that modality off, as TrainModel does.
Result<RoomModel> UpdateModel(const RoomModel& current, const std::vector<TrainingRoom>& new_rooms,
                              const TrainerOptions& options, ThreadPool* pool,
                              const TrainingProgress& progress = nullptr,
                              TrainingReport* report = nullptr,
                              const TrainingCancelled& cancelled = nullptr);

}  // namespace roomcat::categorize

#endif  // ROOMCAT_CORE_CATEGORIZE_TRAINER_H_
