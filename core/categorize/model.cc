#include "core/categorize/model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <tuple>
#include <utility>

#include "core/categorize/recall_balance.h"
#include "core/common/options.h"
#include "core/laser/vocabulary_proto.h"
#include "core/lmvg/lmvg_proto.h"
#include "core/vision/image_intake.h"
#include "core/vision/sensor_image_adapter.h"
#include "roomcat/v1/vocabulary.pb.h"

namespace roomcat::categorize {

bool RoomModel::has_vision() const {
  for (const auto& e : vision.exemplars) {
    if (e.rows() > 0) return true;
  }
  return false;
}

const std::vector<double>* RoomModel::laser_balance_for(LaserVote vote, bool temperature) const {
  for (const LaserBalance& b : laser_balance) {
    if (b.vote == vote && b.temperature == temperature) return &b.weight;
  }
  return nullptr;
}

const FusionCalibration* RoomModel::fusion_for(LaserVote vote, bool temperature,
                                              bool laser_balance) const {
  for (const FusionCalibration& f : fusion) {
    if (f.vote == vote && f.temperature == temperature && f.laser_balance == laser_balance) {
      return &f;
    }
  }
  return nullptr;
}

const char* LearnedUseName(LearnedUse u) {
  switch (u) {
    case LearnedUse::kOff: return "off";
    case LearnedUse::kIfLearned: return "if learned";
    case LearnedUse::kRequired: return "required";
  }
  return "?";
}

namespace {

// "mean vote, τ off, laser balance on": a laser rule in words.
std::string RuleName(LaserVote vote, bool temperature, bool laser_balance) {
  return std::string(LaserVoteName(vote)) + " vote, laser.temperature " +
         (temperature ? "on" : "off") + ", laser balance " + (laser_balance ? "on" : "off");
}

// Per-category weights as the trainer makes them: within [1e-6, 1e6].
Status CheckWeights(const std::string& where, const google::protobuf::RepeatedField<double>& w,
                    const CategorySet& categories) {
  if (w.size() != categories.size()) {
    return InvalidArgumentError(where + " has " + std::to_string(w.size()) + " weights for " +
                                std::to_string(categories.size()) + " categories");
  }
  for (int c = 0; c < w.size(); ++c) {
    // The trainer's weights are within e^±3; far outside, p_c ∝ w_c p_c
    // would overflow or wipe out the vote.
    if (!(w[c] >= 1e-6 && w[c] <= 1e6)) {
      char value[32];
      std::snprintf(value, sizeof value, "%g", w[c]);
      return InvalidArgumentError(where + " weight of " + categories.name(c) + " = " + value +
                                  "; it must be in [1e-6, 1e6]");
    }
  }
  return Status::Ok();
}

}  // namespace

namespace {

const char* CropModeName(vision::CropMode m) {
  switch (m) {
    case vision::CropMode::kSingle: return "single";
    case vision::CropMode::kThreeCrop: return "three";
    case vision::CropMode::kTenCrop: return "ten";
  }
  return "single";
}

std::string FileNameOf(const std::string& path) {
  return path.empty() ? "" : std::filesystem::path(path).filename().string();
}

}  // namespace

Result<vision::DnnExtractorOptions> FeatureConfigFromProto(const v1::VisionFeatureConfig& c,
                                                           const std::string& where) {
  vision::DnnExtractorOptions o;
  o.model_path = c.model_file();
  o.config_path = c.config_file();
  o.output_layer = c.output_layer();
  o.input_width = c.input_width();
  o.input_height = c.input_height();
  if (c.mean_size() != 3) {
    return InvalidArgumentError(where + " has " + std::to_string(c.mean_size()) +
                                " mean values; it needs 3");
  }
  for (int i = 0; i < 3; ++i) o.mean[i] = c.mean(i);
  o.scale = c.scale();
  o.swap_rb = c.swap_rb();
  if (c.crop_mode() == "single") {
    o.crop_mode = vision::CropMode::kSingle;
  } else if (c.crop_mode() == "three") {
    o.crop_mode = vision::CropMode::kThreeCrop;
  } else if (c.crop_mode() == "ten") {
    o.crop_mode = vision::CropMode::kTenCrop;
  } else {
    return InvalidArgumentError(where + " crop_mode '" + c.crop_mode() +
                                "' is not single, three or ten");
  }
  o.ten_crop_short_side = c.ten_crop_short_side();
  o.global_average_pool = c.global_average_pool();
  o.l2_normalize = c.l2_normalize();
  if (o.model_path.empty()) return InvalidArgumentError(where + " has no model_file");
  RC_RETURN_IF_ERROR(o.Validate().WithContext(where));
  return o;
}

void FeatureConfigToProto(const vision::DnnExtractorOptions& o, v1::VisionFeatureConfig* c) {
  c->set_model_file(FileNameOf(o.model_path));
  c->set_config_file(FileNameOf(o.config_path));
  c->set_output_layer(o.output_layer);
  c->set_input_width(o.input_width);
  c->set_input_height(o.input_height);
  for (double m : o.mean) c->add_mean(m);
  c->set_scale(o.scale);
  c->set_swap_rb(o.swap_rb);
  c->set_crop_mode(CropModeName(o.crop_mode));
  c->set_ten_crop_short_side(o.ten_crop_short_side);
  c->set_global_average_pool(o.global_average_pool);
  c->set_l2_normalize(o.l2_normalize);
}

vision::DnnExtractorOptions RecordedWithLocalFiles(const vision::DnnExtractorOptions& recorded,
                                                   const vision::DnnExtractorOptions& local) {
  vision::DnnExtractorOptions out = recorded;
  out.model_path = local.model_path;
  out.config_path = local.config_path;
  out.framework = local.framework;
  out.batch_size = local.batch_size;
  return out;
}

Result<RoomModel> ModelFromProto(const v1::Dictionary& d) {
  RoomModel m;
  std::vector<Category> cats;
  for (const auto& c : d.categories()) cats.push_back({c.name(), c.abbrev().empty() ? c.name() : c.abbrev()});
  RC_ASSIGN_OR_RETURN(m.categories, CategorySet::Create(std::move(cats)));
  const int k = m.categories.size();
  if (!d.laser_vocabulary().empty()) {
    RC_ASSIGN_OR_RETURN(m.vocabulary, laser::ParseVocabulary(d.laser_vocabulary()));
  }
  for (int i = 0; i < d.laser_exemplars_size(); ++i) {
    const auto& e = d.laser_exemplars(i);
    if (e.category() < 0 || e.category() >= k) {
      return InvalidArgumentError("laser exemplar " + std::to_string(i) + " has category " +
                                  std::to_string(e.category()));
    }
    auto g = lmvg::FromProto(e.graph());
    if (!g.ok()) return g.status().WithContext("laser exemplar " + std::to_string(i));
    m.laser_exemplars.push_back(std::move(*g));
    m.laser_categories.push_back(e.category());
  }
  if (m.has_laser() && m.vocabulary.empty()) {
    return InvalidArgumentError("dictionary has laser exemplars but no laser vocabulary");
  }
  if (d.vision_exemplars_size() > 0) {
    const int dim = d.vision_exemplars(0).feature_size();
    std::vector<int> count(k, 0);
    for (const auto& e : d.vision_exemplars()) {
      if (e.category() < 0 || e.category() >= k || e.feature_size() != dim) {
        return InvalidArgumentError("vision exemplar with bad category or feature length");
      }
      ++count[e.category()];
    }
    m.vision.categories = m.categories;
    m.vision.exemplars.resize(k);
    for (int c = 0; c < k; ++c) m.vision.exemplars[c].resize(count[c], dim);
    std::vector<int> row(k, 0);
    for (const auto& e : d.vision_exemplars()) {
      const int c = e.category();
      for (int j = 0; j < dim; ++j) m.vision.exemplars[c](row[c], j) = e.feature(j);
      ++row[c];
    }
    m.vision.temperature = d.vision_temperature();
    RC_RETURN_IF_ERROR(m.vision.Validate().WithContext("vision dictionary"));
    if (!(m.vision.temperature > 0)) {
      return InvalidArgumentError("dictionary has vision exemplars but no temperature");
    }
  }
  m.feature_extractor = d.feature_extractor();
  if (d.has_feature_config()) {
    RC_ASSIGN_OR_RETURN(m.feature_config,
                        FeatureConfigFromProto(d.feature_config(), "dictionary feature_config"));
  }
  m.laser_weight = d.laser_weight();
  for (const auto& [name, value] :
       {std::pair{"laser_temperature_mean_vote", d.laser_temperature_mean_vote()},
        std::pair{"laser_temperature_best_vote", d.laser_temperature_best_vote()}}) {
    if (!(value >= 0) || !std::isfinite(value)) {
      return InvalidArgumentError(std::string("dictionary has ") + name + " = " +
                                  std::to_string(value) + "; it must be finite and ≥ 0");
    }
  }
  m.laser_temperature_mean = d.laser_temperature_mean_vote();
  m.laser_temperature_best = d.laser_temperature_best_vote();
  for (int i = 0; i < d.laser_recall_balance_size(); ++i) {
    const v1::LaserRecallBalance& b = d.laser_recall_balance(i);
    const std::string where = "dictionary laser_recall_balance[" + std::to_string(i) + "]";
    auto vote = ParseLaserVote(b.vote());
    if (!vote.ok()) return vote.status().WithContext(where);
    RC_RETURN_IF_ERROR(CheckWeights(where, b.weight(), m.categories));
    if (m.laser_exemplars.empty()) {
      return InvalidArgumentError(where + " is set, but the dictionary has no laser exemplars");
    }
    if (b.temperature() && !(m.laser_temperature(*vote) > 0)) {
      return InvalidArgumentError(where + " is for the " + b.vote() +
                                  " vote with temperature on, but the dictionary has no τ for it");
    }
    if (m.laser_balance_for(*vote, b.temperature()) != nullptr) {
      return InvalidArgumentError(where + " repeats the " + b.vote() + " vote with temperature " +
                                  (b.temperature() ? "on" : "off"));
    }
    m.laser_balance.push_back({*vote, b.temperature(), {b.weight().begin(), b.weight().end()}});
  }
  for (int i = 0; i < d.fusion_size(); ++i) {
    const v1::FusionCalibration& f = d.fusion(i);
    const std::string where = "dictionary fusion[" + std::to_string(i) + "]";
    auto vote = ParseLaserVote(f.vote());
    if (!vote.ok()) return vote.status().WithContext(where);
    if (!(f.laser_weight() >= 0 && f.laser_weight() <= 1)) {
      return InvalidArgumentError(where + " laser_weight = " + std::to_string(f.laser_weight()) +
                                  "; it must be in [0, 1]");
    }
    if (f.fused_balance_size() > 0) {
      RC_RETURN_IF_ERROR(CheckWeights(where + " fused_balance", f.fused_balance(), m.categories));
    }
    if (f.weight_source() != "training rooms" && f.weight_source() != "fixed") {
      return InvalidArgumentError(where + " weight_source '" + f.weight_source() +
                                  "' is neither 'training rooms' nor 'fixed'");
    }
    if (m.fusion_for(*vote, f.temperature(), f.laser_balance()) != nullptr) {
      return InvalidArgumentError(where + " repeats the rule " +
                                  RuleName(*vote, f.temperature(), f.laser_balance()));
    }
    FusionCalibration c;
    c.vote = *vote;
    c.temperature = f.temperature();
    c.laser_balance = f.laser_balance();
    c.laser_weight = f.laser_weight();
    c.weight_fitted = f.weight_source() == "training rooms";
    c.fused_balance.assign(f.fused_balance().begin(), f.fused_balance().end());
    c.rooms = f.rooms();
    m.fusion.push_back(std::move(c));
  }
  m.training_sessions.assign(d.training_sessions().begin(), d.training_sessions().end());
  std::sort(m.training_sessions.begin(), m.training_sessions.end());
  m.training_sessions.erase(std::unique(m.training_sessions.begin(), m.training_sessions.end()),
                            m.training_sessions.end());
  return m;
}

v1::Dictionary ModelToProto(const RoomModel& m) {
  v1::Dictionary d;
  for (const Category& c : m.categories.categories()) {
    auto* out = d.add_categories();
    out->set_name(c.name);
    out->set_abbrev(c.abbrev);
  }
  if (!m.vocabulary.empty()) d.set_laser_vocabulary(laser::SerializeVocabulary(m.vocabulary));
  for (std::size_t i = 0; i < m.laser_exemplars.size(); ++i) {
    auto* e = d.add_laser_exemplars();
    e->set_category(m.laser_categories[i]);
    *e->mutable_graph() = lmvg::ToProto(m.laser_exemplars[i]);
  }
  for (int c = 0; c < static_cast<int>(m.vision.exemplars.size()); ++c) {
    const auto& rows = m.vision.exemplars[c];
    for (int r = 0; r < rows.rows(); ++r) {
      auto* e = d.add_vision_exemplars();
      e->set_category(c);
      for (int j = 0; j < rows.cols(); ++j) e->add_feature(rows(r, j));
    }
  }
  d.set_vision_temperature(m.vision.temperature);
  d.set_feature_extractor(m.feature_extractor);
  if (m.feature_config) FeatureConfigToProto(*m.feature_config, d.mutable_feature_config());
  d.set_laser_weight(m.laser_weight);
  d.set_laser_temperature_mean_vote(m.laser_temperature_mean);
  d.set_laser_temperature_best_vote(m.laser_temperature_best);
  for (const LaserBalance& b : m.laser_balance) {
    auto* out = d.add_laser_recall_balance();
    out->set_vote(LaserVoteName(b.vote));
    out->set_temperature(b.temperature);
    for (double w : b.weight) out->add_weight(w);
  }
  for (const FusionCalibration& f : m.fusion) {
    auto* out = d.add_fusion();
    out->set_vote(LaserVoteName(f.vote));
    out->set_temperature(f.temperature);
    out->set_laser_balance(f.laser_balance);
    out->set_laser_weight(f.laser_weight);
    for (double w : f.fused_balance) out->add_fused_balance(w);
    out->set_rooms(f.rooms);
    out->set_weight_source(f.weight_fitted ? "training rooms" : "fixed");
  }
  for (const std::string& id : m.training_sessions) d.add_training_sessions(id);
  return d;
}

Status RuntimeOptions::Validate() const {
  return FirstError({pipeline.Validate(), matching.Validate(), batch.Validate(),
                     vision.Validate(), features.Validate()});
}

Result<std::shared_ptr<const ModelRuntime>> ModelRuntime::Create(
    std::shared_ptr<const RoomModel> model, const RuntimeOptions& options, ThreadPool* pool) {
  RC_RETURN_IF_ERROR(options.Validate());
  std::shared_ptr<ModelRuntime> rt(new ModelRuntime(std::move(model), options));
  RC_ASSIGN_OR_RETURN(auto matcher, matching::MakeFastMatcher(options.matching));
  rt->matcher_ = std::make_unique<matching::BatchMatcher>(
      std::shared_ptr<const matching::GraphMatcher>(std::move(matcher)), options.batch, pool);
  for (const auto& g : rt->model_->laser_exemplars) {
    rt->hashed_exemplars_.push_back(matching::Hashed(g));
  }
  if (options.laser_temperature && rt->model_->has_laser() &&
      !(rt->model_->laser_temperature(options.laser_vote) > 0)) {
    return FailedPreconditionError(
        std::string("the laser temperature is on, but the dictionary has no τ for the ") +
        LaserVoteName(options.laser_vote) +
        " vote (it was trained before laser τ was calibrated): retrain it, or turn "
        "laser.temperature off");
  }
  if (options.laser_balance != LearnedUse::kOff && rt->model_->has_laser()) {
    const std::vector<double>* b =
        rt->model_->laser_balance_for(options.laser_vote, options.laser_temperature);
    if (b != nullptr) {
      rt->laser_balance_ = *b;
    } else if (options.laser_balance == LearnedUse::kRequired) {
      return FailedPreconditionError(
          std::string("the laser recall balance is on, but the dictionary has none for the ") +
          LaserVoteName(options.laser_vote) + " vote with laser.temperature " +
          (options.laser_temperature ? "on" : "off") +
          " (it was trained before the balance was fitted): retrain it, or turn "
          "laser.balance off");
    }
  }
  rt->fusion_weight_ = rt->model_->laser_weight;
  const FusionCalibration* fusion = rt->model_->fusion_for(
      options.laser_vote, options.laser_temperature, !rt->laser_balance_.empty());
  const std::string rule =
      RuleName(options.laser_vote, options.laser_temperature, !rt->laser_balance_.empty());
  const bool both = rt->model_->has_laser() && rt->model_->has_vision();
  if (both && options.fusion_weight != LearnedUse::kOff) {
    if (fusion != nullptr) {
      rt->fusion_weight_ = fusion->laser_weight;
    } else if (options.fusion_weight == LearnedUse::kRequired) {
      return FailedPreconditionError(
          "fusion.learned_weight is on, but the dictionary has no fusion weight learned for "
          "the " + rule + " (it was trained before fusion was calibrated): retrain it, or "
          "turn fusion.learned_weight off");
    }
  }
  if (both && options.fused_balance != LearnedUse::kOff) {
    if (fusion != nullptr && !fusion->fused_balance.empty()) {
      rt->fused_balance_ = fusion->fused_balance;
    } else if (options.fused_balance == LearnedUse::kRequired) {
      return FailedPreconditionError(
          "fusion.balance is on, but the dictionary has no fused recall balance for the " +
          rule + " (it was trained before fusion was calibrated, or its training rooms did "
          "not cover every category): retrain it, or turn fusion.balance off");
    }
  }
  if (rt->model_->has_vision()) {
    vision::FeatureExtractorOptions features = options.features;
    if (const auto& recorded = rt->model_->feature_config) {
      if (features.dnn.model_path.empty()) {
        return FailedPreconditionError(
            "the dictionary's vision exemplars come from the CNN '" + recorded->model_path +
            "' (layer '" + recorded->output_layer +
            "'), but this server has no vision model: set vision { model_path model_config_path "
            "} to that model's files");
      }
      for (const auto& [what, mine, theirs] :
           {std::tuple{"model_path", FileNameOf(features.dnn.model_path),
                       FileNameOf(recorded->model_path)},
            std::tuple{"model_config_path", FileNameOf(features.dnn.config_path),
                       FileNameOf(recorded->config_path)}}) {
        if (mine != theirs) {
          return FailedPreconditionError(std::string("vision.") + what + " names '" + mine +
                                         "' but the dictionary's exemplars come from '" +
                                         theirs + "'");
        }
      }
      features.dnn = RecordedWithLocalFiles(*recorded, features.dnn);
    }
    RC_ASSIGN_OR_RETURN(auto extractor, vision::CreateFeatureExtractor(features));
    const int dim = rt->model_->vision.dimension();
    if (extractor->name() != rt->model_->feature_extractor || extractor->dimension() != dim) {
      return FailedPreconditionError(
          "the dictionary's vision exemplars come from feature extractor '" +
          rt->model_->feature_extractor + "' (" + std::to_string(dim) +
          "-d) but this server is configured with '" + extractor->name() + "' (" +
          std::to_string(extractor->dimension()) + "-d)");
    }
    RC_ASSIGN_OR_RETURN(auto parts, vision::VisionPartExtractor::Create(
                                        options.vision, std::move(extractor)));
    rt->vision_.emplace(std::move(parts));
  }
  return std::shared_ptr<const ModelRuntime>(std::move(rt));
}

Result<std::vector<laser::TourLmvg>> ModelRuntime::Lmvgs(
    const sensor::RoomSession& session, std::vector<std::string>* misses) const {
  if (!model_->has_laser()) return std::vector<laser::TourLmvg>{};
  return laser::BuildSessionLmvgs(session, model_->vocabulary, options_.pipeline, misses);
}

Result<Distribution> ModelRuntime::LaserVote(const lmvg::Graph& graph) const {
  const int k = num_categories();
  if (!model_->has_laser()) return Distribution::Unavailable(k);
  const matching::HashedGraph query = matching::Hashed(graph);
  RC_ASSIGN_OR_RETURN(std::vector<double> psi,
                      matcher_->PsiAgainst(query, hashed_exemplars_));
  std::vector<std::vector<double>> by_category(k);
  for (std::size_t i = 0; i < psi.size(); ++i) {
    by_category[model_->laser_categories[i]].push_back(psi[i]);
  }
  return LaserVoteDistribution(
      by_category, options_.laser_vote,
      options_.laser_temperature ? model_->laser_temperature(options_.laser_vote) : 0.0);
}

Result<Distribution> ModelRuntime::VisionVote(const sensor::Image& image) const {
  const int k = num_categories();
  if (!vision_) {
    // No vision modality: nothing votes, but a corrupt image is still bad
    // input (README "Bad input"), whichever dictionary is active.
    RC_RETURN_IF_ERROR(vision::DecodeToBgr(vision::ViewOf(image)).status());
    return Distribution::Unavailable(k);
  }
  RC_ASSIGN_OR_RETURN(vision::VisionParts parts, vision_->Extract(vision::ViewOf(image)));
  RC_ASSIGN_OR_RETURN(std::vector<double> p,
                      vision::CategorizeImage(parts.features, model_->vision));
  return Distribution{std::move(p), true};
}

std::string ModelRuntime::Describe() const {
  std::string out = std::string(LaserVoteName(options_.laser_vote)) + " laser vote, τ " +
                    (options_.laser_temperature ? "on" : "off") + ", laser balance " +
                    (laser_balance_.empty() ? "off" : "on") + ", w " +
                    std::to_string(fusion_weight_).substr(0, 4);
  const FusionCalibration* f = model_->fusion_for(options_.laser_vote,
                                                  options_.laser_temperature,
                                                  !laser_balance_.empty());
  if (f != nullptr && f->laser_weight == fusion_weight_) {
    out += f->weight_fitted ? " (learned)" : " (fixed at training)";
  }
  out += ", fused balance ";
  out += fused_balance_.empty() ? "off" : "on";
  return out;
}

std::string SessionVotes::LaserReason() const {
  if (!laser_.empty()) return "";
  if (laser_misses_.empty()) return "no LMVG (no tour ended yet, or no scans)";
  std::string out = "no LMVG: ";
  const std::size_t shown = std::min<std::size_t>(laser_misses_.size(), 3);
  for (std::size_t i = 0; i < shown; ++i) out += (i ? "; " : "") + laser_misses_[i];
  if (laser_misses_.size() > shown) {
    out += "; and " + std::to_string(laser_misses_.size() - shown) + " more tours";
  }
  return out;
}

Result<RoomAnswer> SessionVotes::Answer(const ModelRuntime& runtime) const {
  RC_ASSIGN_OR_RETURN(RoomAnswer a, Answer(runtime.fusion_weight(), runtime.laser_balance(),
                                           runtime.fused_balance()));
  if (!runtime.model().has_laser()) a.laser_reason = "the dictionary has no laser model";
  if (!runtime.model().has_vision()) a.vision_reason = "the dictionary has no vision model";
  return a;
}

Result<RoomAnswer> SessionVotes::Answer(double laser_weight,
                                        const std::vector<double>& laser_balance,
                                        const std::vector<double>& fused_balance) const {
  RoomAnswer a;
  RC_ASSIGN_OR_RETURN(a.laser, SoftVote(laser_, k_));
  if (!laser_balance.empty()) {
    RC_ASSIGN_OR_RETURN(a.laser, ApplyRecallBalance(a.laser, laser_balance));
  }
  RC_ASSIGN_OR_RETURN(a.vision, SoftVote(vision_, k_));
  RC_ASSIGN_OR_RETURN(a.fused, Fuse(a.laser, a.vision, laser_weight));
  if (!fused_balance.empty() && a.laser.available && a.vision.available) {
    RC_ASSIGN_OR_RETURN(a.fused, ApplyRecallBalance(a.fused, fused_balance));
  }
  a.lmvgs = static_cast<int>(laser_.size());
  a.images = static_cast<int>(vision_.size());
  if (!a.laser.available) a.laser_reason = LaserReason();
  if (!a.vision.available) a.vision_reason = "no images";
  if (!a.fused.available) a.fused_reason = "neither laser nor vision answered";
  return a;
}

Result<RoomAnswer> CategorizeSession(const ModelRuntime& runtime,
                                     const sensor::RoomSession& session) {
  SessionVotes votes(runtime.num_categories());
  std::vector<std::string> misses;
  RC_ASSIGN_OR_RETURN(auto tours, runtime.Lmvgs(session, &misses));
  for (std::string& m : misses) votes.AddLaserMiss(std::move(m));
  for (const auto& t : tours) {
    RC_ASSIGN_OR_RETURN(Distribution d, runtime.LaserVote(t.graph));
    votes.AddLaser(d);
  }
  for (std::size_t i = 0; i < session.images.size(); ++i) {
    // Without a vision modality the image is only checked (VisionVote).
    auto d = runtime.VisionVote(session.images[i]);
    if (!d.ok()) return d.status().WithContext("image " + std::to_string(i));
    if (runtime.model().has_vision()) votes.AddVision(*d);
  }
  return votes.Answer(runtime);
}

}  // namespace roomcat::categorize
