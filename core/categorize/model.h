#ifndef ROOMCAT_CORE_CATEGORIZE_MODEL_H_
#define ROOMCAT_CORE_CATEGORIZE_MODEL_H_

// A learned room model: the laser part vocabulary, the category-specific
// exemplars of both modalities, the vision temperature and the fusion weight
// (paper §6). Converted to and from roomcat.v1.Dictionary, the stored and
// exchanged form.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/categorize/distribution.h"
#include "core/categorize/fusion_calibration.h"
#include "core/common/categories.h"
#include "core/common/status.h"
#include "core/common/thread_pool.h"
#include "core/laser/pipeline.h"
#include "core/laser/vocabulary.h"
#include "core/lmvg/lmvg.h"
#include "core/matching/batch_matcher.h"
#include "core/sensor/sensor_types.h"
#include "core/vision/feature_extractor.h"
#include "core/vision/vision_parts.h"
#include "core/vision/vision_voting.h"
#include "roomcat/v1/dictionary.pb.h"

namespace roomcat::categorize {

// The laser recall balance of one vote rule: per-category weights on a
// room's laser distribution (p_c ∝ w_c p_c, categorize::ApplyRecallBalance),
// fitted at training on the training rooms' distributions under that rule.
struct LaserBalance {
  LaserVote vote = LaserVote::kMean;
  bool temperature = false;    // softmax(μ/τ) on (RuntimeOptions::laser_temperature)
  std::vector<double> weight;  // one per category, > 0
};

struct RoomModel {
  CategorySet categories;
  laser::Vocabulary vocabulary;
  std::vector<lmvg::Graph> laser_exemplars;
  std::vector<CategoryId> laser_categories;  // one per laser exemplar
  vision::VisionDictionary vision;           // empty exemplars: no vision modality
  std::string feature_extractor;             // FeatureExtractor::name() the features came from
  // The CNN options the vision features came from (model_path and
  // config_path hold file names only); absent for the built-in descriptor
  // and in dictionaries from before it was recorded.
  std::optional<vision::DnnExtractorOptions> feature_config;
  double laser_weight = kPaperLaserWeight;   // w of eq. (9), paper §7.3.3
  // softmax(μ/τ) temperatures of the two laser vote rules, calibrated at
  // training (0: not calibrated). Used only with RuntimeOptions::laser_temperature.
  double laser_temperature_mean = 0;
  double laser_temperature_best = 0;
  // One per vote rule the trainer could fit (mean / best vote, τ off / on);
  // empty for dictionaries trained before the balance was. Used only with
  // RuntimeOptions::laser_balance.
  std::vector<LaserBalance> laser_balance;
  // Fusion learned at training, one per laser rule (vote, τ, laser balance);
  // empty for dictionaries trained before it was, or without both
  // modalities (then answers fuse with laser_weight, no fused balance).
  std::vector<FusionCalibration> fusion;
  // Session ids of the rooms learned from (sorted, unique): what an
  // incremental retrain has already seen.
  std::vector<std::string> training_sessions;

  bool has_laser() const { return !laser_exemplars.empty(); }
  double laser_temperature(LaserVote vote) const {
    return vote == LaserVote::kBest ? laser_temperature_best : laser_temperature_mean;
  }
  bool has_vision() const;
  // The balance of a rule; nullptr when the dictionary has none for it.
  const std::vector<double>* laser_balance_for(LaserVote vote, bool temperature) const;
  // The fusion learned for a laser rule; nullptr when the dictionary has none.
  const FusionCalibration* fusion_for(LaserVote vote, bool temperature, bool laser_balance) const;
};

// How the runtime uses a parameter the dictionary may have learned:
// never; when the dictionary has it (else without it, and the server says
// so); or always (a dictionary without it is refused, FAILED_PRECONDITION
// naming the parameter).
enum class LearnedUse { kOff, kIfLearned, kRequired };
const char* LearnedUseName(LearnedUse u);  // "off" | "if learned" | "required"

Result<RoomModel> ModelFromProto(const v1::Dictionary& dictionary);
// The CNN options a dictionary records (Dictionary.feature_config), and back;
// `where` names the message in errors. model_file / config_file are file
// names only.
Result<vision::DnnExtractorOptions> FeatureConfigFromProto(const v1::VisionFeatureConfig& c,
                                                           const std::string& where);
void FeatureConfigToProto(const vision::DnnExtractorOptions& o, v1::VisionFeatureConfig* c);
// What a dictionary recorded of its CNN, with this machine's files (paths,
// framework, batch size): how a server describes images for it.
vision::DnnExtractorOptions RecordedWithLocalFiles(const vision::DnnExtractorOptions& recorded,
                                                   const vision::DnnExtractorOptions& local);
v1::Dictionary ModelToProto(const RoomModel& model);

// What categorizing needs besides the model: matchers, the vision pipeline.
struct RuntimeOptions {
  laser::PipelineOptions pipeline;
  matching::MatchingOptions matching;
  matching::BatchOptions batch;
  vision::VisionPipelineOptions vision;
  vision::FeatureExtractorOptions features;  // must give the model's extractor
  // μ_i of eq. (8): the paper's mean ψ to category i's exemplars, or the best
  // one (more balanced across categories in
  // docs/experiments/2026-12-13-separability-best-vote.md).
  LaserVote laser_vote = LaserVote::kMean;
  // P = softmax(μ/τ) with the dictionary's τ for `laser_vote`, instead of
  // eq. (8)'s μ_i / Σ μ_j: laser votes with a confidence learned the way
  // vision's is (docs/experiments/2026-12-13-separability-best-vote.md). Off = paper.
  bool laser_temperature = false;
  // Each room's laser distribution weighted per category by the
  // dictionary's recall balance for this rule (laser_vote,
  // laser_temperature), before fusion. Not in the paper: it evens out
  // eq. (8)'s category bias (docs/experiments/2026-12-14-ten-draws.md).
  // Default: applied when the dictionary has it
  // (docs/experiments/2026-12-17-std-penalty.md).
  LearnedUse laser_balance = LearnedUse::kIfLearned;
  // Fusion (docs/spec.md §10.1): the dictionary's w learned for this laser
  // rule instead of its single laser_weight, and the fused answer's recall
  // balance. Default: used when the dictionary has them.
  LearnedUse fusion_weight = LearnedUse::kIfLearned;
  LearnedUse fused_balance = LearnedUse::kIfLearned;
  Status Validate() const;
};

// A model ready to categorize: compiled once (on activation), shared by every
// session that started on it. Thread-safe.
class ModelRuntime {
 public:
  // FAILED_PRECONDITION when the configured feature extractor is not the one
  // the model's vision exemplars were learned with. With a model that
  // records its CNN options (RoomModel::feature_config), the server's config
  // gives only the model files (whose names must match) and the rest comes
  // from the model.
  static Result<std::shared_ptr<const ModelRuntime>> Create(std::shared_ptr<const RoomModel> model,
                                                            const RuntimeOptions& options,
                                                            ThreadPool* pool);

  const RoomModel& model() const { return *model_; }
  const RuntimeOptions& options() const { return options_; }
  int num_categories() const { return model_->categories.size(); }
  // The recall balance applied to a room's laser distribution (empty: none).
  const std::vector<double>& laser_balance() const { return laser_balance_; }
  // w of eq. (9) the answers fuse with, and the fused recall balance (empty:
  // none), as chosen from the dictionary by the options.
  double fusion_weight() const { return fusion_weight_; }
  const std::vector<double>& fused_balance() const { return fused_balance_; }
  // One line saying which learned parameters this runtime applies.
  std::string Describe() const;

  // The LMVGs of a session's scans, one per short tour.
  // `misses`, when given, gets why each tour gave no LMVG
  // (laser::BuildSessionLmvgs).
  Result<std::vector<laser::TourLmvg>> Lmvgs(const sensor::RoomSession& session,
                                             std::vector<std::string>* misses = nullptr) const;
  // Eq. (8) for one LMVG: ψ to every exemplar, averaged per category (or the
  // best of them, RuntimeOptions::laser_vote), then μ_i / Σ μ_j or, with
  // RuntimeOptions::laser_temperature, softmax(μ/τ).
  Result<Distribution> LaserVote(const lmvg::Graph& graph) const;
  // Per-image soft vote of its parts (SPEC §10). Unavailable without a vision
  // dictionary.
  Result<Distribution> VisionVote(const sensor::Image& image) const;

 private:
  ModelRuntime(std::shared_ptr<const RoomModel> model, const RuntimeOptions& options)
      : model_(std::move(model)), options_(options) {}

  std::shared_ptr<const RoomModel> model_;
  RuntimeOptions options_;
  std::vector<double> laser_balance_;
  double fusion_weight_ = kPaperLaserWeight;
  std::vector<double> fused_balance_;
  std::vector<matching::HashedGraph> hashed_exemplars_;
  std::unique_ptr<matching::BatchMatcher> matcher_;  // thread-safe, caches ψ
  std::optional<vision::VisionPartExtractor> vision_;
};

// A room's answer: per modality and fused (SPEC §10).
struct RoomAnswer {
  Distribution laser;
  Distribution vision;
  Distribution fused;
  int lmvgs = 0;
  int images = 0;
  // Why a modality has no answer (docs/spec.md §5.2); empty when available.
  std::string laser_reason;
  std::string vision_reason;
  std::string fused_reason;
};

// Accumulates the votes of one session as its LMVGs and images arrive.
class SessionVotes {
 public:
  explicit SessionVotes(int num_categories) : k_(num_categories) {}
  void AddLaser(const Distribution& d) { laser_.push_back(d); }
  void AddVision(const Distribution& d) { vision_.push_back(d); }
  // A tour that gave no LMVG, and why ("tour @F (N scans): REASON").
  void AddLaserMiss(std::string why) { laser_misses_.push_back(std::move(why)); }
  // Why the laser has no answer so far ("" while it has one): the tours
  // that gave no LMVG (the first three, and how many more), or "no scans".
  std::string LaserReason() const;
  // The room's laser distribution is the soft vote of its LMVGs, weighted by
  // `laser_balance` when that is not empty; then the pool of eq. (9), then
  // the fused answer weighted by `fused_balance` when that is not empty.
  Result<RoomAnswer> Answer(double laser_weight, const std::vector<double>& laser_balance = {},
                            const std::vector<double>& fused_balance = {}) const;
  // As the runtime answers: its fusion weight and balances.
  Result<RoomAnswer> Answer(const ModelRuntime& runtime) const;

 private:
  int k_;
  std::vector<Distribution> laser_;
  std::vector<Distribution> vision_;
  std::vector<std::string> laser_misses_;
};

// The whole session at once (offline evaluation, one-shot RPC).
Result<RoomAnswer> CategorizeSession(const ModelRuntime& runtime,
                                     const sensor::RoomSession& session);

}  // namespace roomcat::categorize

#endif  // ROOMCAT_CORE_CATEGORIZE_MODEL_H_
