#include "server/config.h"

#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include "core/categorize/distribution.h"
#include "core/categorize/model.h"
#include "core/categorize/trainer.h"
#include "core/common/categories.h"
#include "core/common/options.h"

namespace roomcat::server {
namespace {

namespace pb = google::protobuf;

// The keepalive intervals' upper bound (a day): gRPC takes them as int
// milliseconds.
constexpr double kMaxKeepaliveS = 86400;

// Collects parser errors as "source:line:col: message (in: `the line`)" so a
// type error names its field even when protobuf's message does not.
class CollectErrors : public pb::io::ErrorCollector {
 public:
  CollectErrors(std::string_view source, std::string_view text) : source_(source) {
    std::size_t start = 0;
    while (start <= text.size()) {
      const std::size_t end = text.find('\n', start);
      lines_.emplace_back(text.substr(start, end == std::string_view::npos ? text.npos
                                                                            : end - start));
      if (end == std::string_view::npos) break;
      start = end + 1;
    }
  }
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    Add(line, column, message);
  }
  void AddWarning(int line, pb::io::ColumnNumber column, const std::string& message) override {
    Add(line, column, "warning: " + message);
  }
  const std::string& text() const { return text_; }

 private:
  void Add(int line, pb::io::ColumnNumber column, const std::string& message) {
    if (!text_.empty()) text_ += "; ";
    // Lines and columns are 0-based in the tokenizer.
    text_ += source_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " +
             message;
    if (line >= 0 && line < static_cast<int>(lines_.size())) {
      text_ += " (in: `" + lines_[line] + "`)";
    }
  }
  std::string source_;
  std::vector<std::string> lines_;
  std::string text_;
};

Status CheckMin(std::string_view field, double value, double min) {
  if (value < min) {
    return InvalidArgumentError(std::string(field) + " must be >= " + FormatOptionValue(min) +
                                ", got " + FormatOptionValue(value));
  }
  return Status::Ok();
}

Status CheckLaserVote(const std::string& value) {
  // The names are core's (categorize::ParseLaserVote); the message names the field.
  auto vote = categorize::ParseLaserVote(value);
  if (vote.ok()) return Status::Ok();
  const std::string m = vote.status().message();
  constexpr std::string_view kCore = "laser vote";
  return InvalidArgumentError("laser.vote" +
                              (m.rfind(kCore, 0) == 0 ? m.substr(kCore.size()) : ": " + m));
}

// A server retrains incrementally by default, and Affinity Propagation has
// no incremental mode: only greedy and MCABE are offered.
Status CheckVisionMethod(const std::string& value) {
  auto method = categorize::ParseDictionaryMethod(value);
  if (method.ok() && *method != categorize::DictionaryMethod::kAffinityPropagation) {
    return Status::Ok();
  }
  return InvalidArgumentError("learning.vision_method '" + value +
                              "': greedy or mcabe (the paper's)");
}

}  // namespace

// Where the core has the option, its struct's default is the server's: one
// source (tests/server/options_defaults_test.cc checks the proto's comments).
void ApplyDefaults(v1::ServerOptions* o) {
  const categorize::TrainerOptions trainer;
  const categorize::RuntimeOptions& runtime = trainer.runtime;
  const laser::Layer1Options& layer1 = trainer.vocabulary.layer1;
  if (!o->has_listen_address()) o->set_listen_address("127.0.0.1:50051");
  if (!o->has_database_path()) o->set_database_path("roomcat.db");
  if (!o->has_compute_threads()) o->set_compute_threads(0);
  if (!o->has_max_queued_tasks()) o->set_max_queued_tasks(256);
  if (!o->has_default_deadline_s()) o->set_default_deadline_s(300);
  if (!o->has_shutdown_grace_s()) o->set_shutdown_grace_s(10);
  if (!o->has_idle_memory_trim_s()) o->set_idle_memory_trim_s(10);
  if (!o->has_metrics_address()) o->set_metrics_address("");
  if (!o->has_export_chunk_bytes()) o->set_export_chunk_bytes(1 << 20);
  if (!o->has_max_message_bytes()) o->set_max_message_bytes(64ll << 20);
  // laser_weight, laser.balance and fusion stay unset: unset has a meaning
  // of its own (learned / used when the dictionary has it).
  if (!o->has_reflection()) o->set_reflection(true);
  if (!o->has_max_dictionary_bytes()) o->set_max_dictionary_bytes(1ll << 30);

  auto* s = o->mutable_session_limits();
  if (!s->has_max_scans()) s->set_max_scans(20000);
  if (!s->has_max_images()) s->set_max_images(200);
  if (!s->has_max_image_bytes()) s->set_max_image_bytes(16ll << 20);
  if (!s->has_max_session_bytes()) s->set_max_session_bytes(256ll << 20);
  if (!s->has_max_active_sessions()) s->set_max_active_sessions(64);
  if (!s->has_idle_timeout_s()) s->set_idle_timeout_s(120);

  auto* m = o->mutable_matching();
  if (!m->has_sigma_eta()) m->set_sigma_eta(runtime.matching.sigma_eta);
  if (!m->has_sigma_d()) m->set_sigma_d(runtime.matching.sigma_d);
  if (!m->has_sigma_alpha()) m->set_sigma_alpha(runtime.matching.sigma_alpha);
  if (!m->has_merge_radius()) m->set_merge_radius(runtime.matching.merge_radius);
  // The server's own: half the offline matcher's (matching::BatchOptions),
  // bounding a long-running process's memory.
  if (!m->has_cache_capacity()) m->set_cache_capacity(100000);

  auto* l = o->mutable_laser();
  if (!l->has_fragment_length()) l->set_fragment_length(layer1.fragment_length);
  if (!l->has_chain_break_jump()) l->set_chain_break_jump(layer1.chain_break_jump);
  if (!l->has_tour_length()) l->set_tour_length(runtime.pipeline.local_map.scans_per_map);
  if (!l->has_node_keep_fraction())
    l->set_node_keep_fraction(runtime.pipeline.lmvg.node_keep_fraction);
  if (!l->has_vote()) l->set_vote(categorize::LaserVoteName(runtime.laser_vote));
  if (!l->has_temperature()) l->set_temperature(runtime.laser_temperature);
  if (!l->has_min_tour_scans()) l->set_min_tour_scans(runtime.pipeline.min_tour_scans);
  if (!l->has_min_parts()) l->set_min_parts(runtime.pipeline.min_parts);
  if (!l->has_path_break_gap_s()) l->set_path_break_gap_s(runtime.pipeline.path_break_gap_s);

  auto* v = o->mutable_vision();
  if (!v->has_resize_width()) v->set_resize_width(runtime.vision.target_width);
  if (!v->has_min_diagonal_fraction())
    v->set_min_diagonal_fraction(runtime.vision.filter.min_diagonal_fraction);
  if (!v->has_min_side_ratio()) v->set_min_side_ratio(runtime.vision.filter.min_side_ratio);
  if (!v->has_max_overlap()) v->set_max_overlap(runtime.vision.filter.max_overlap_fraction);

  auto* u = o->mutable_upstream();
  if (!u->has_initial_backoff_s()) u->set_initial_backoff_s(0.5);
  if (!u->has_max_backoff_s()) u->set_max_backoff_s(30);
  if (!u->has_forward_interval_s()) u->set_forward_interval_s(5);
  if (!u->has_keepalive_s()) u->set_keepalive_s(1);
  if (!u->has_keepalive_timeout_s()) u->set_keepalive_timeout_s(5);
  if (!o->has_min_ping_interval_s()) o->set_min_ping_interval_s(0.5);

  auto* g = o->mutable_learning();
  if (!g->has_batch_size()) g->set_batch_size(trainer.vision_batching.batch_size);
  if (!g->has_max_dictionary_size()) g->set_max_dictionary_size(trainer.max_vision_exemplars);
  if (!g->has_max_laser_exemplars()) g->set_max_laser_exemplars(trainer.max_laser_exemplars);
  if (!g->has_seed()) g->set_seed(trainer.vision_batching.seed);
  if (!g->has_laser_balance_std_penalty())
    g->set_laser_balance_std_penalty(trainer.laser_balance_std_penalty);
  if (!g->has_vision_method())
    g->set_vision_method(categorize::DictionaryMethodName(trainer.vision_method));
}

Status ValidateAuthOptions(const v1::AuthOptions& auth) {
  // A shared token could not tell its holders apart (sessions are checked
  // against the token's robot, roles against its entry).
  std::map<std::string, std::string> holder_of_token;
  auto add = [&](std::string_view field, const auto& tokens) -> Status {
    for (const auto& [name, token] : tokens) {
      const std::string holder = std::string(field) + "['" + name + "']";
      if (token.empty()) return InvalidArgumentError("auth." + holder + " is empty");
      if (token == kRedacted) {
        return InvalidArgumentError("auth." + holder + " is " + kRedacted +
                                    " (copied from --print-config): give the real token");
      }
      auto [it, fresh] = holder_of_token.emplace(token, holder);
      if (!fresh) {
        return InvalidArgumentError("auth: " + it->second + " and " + holder +
                                    " share a token; give each its own");
      }
    }
    return Status::Ok();
  };
  RC_RETURN_IF_ERROR(add("robot_tokens", auth.robot_tokens()));
  RC_RETURN_IF_ERROR(add("operator_tokens", auth.operator_tokens()));
  for (const std::string& relay : auth.relay_robots()) {
    if (!auth.robot_tokens().contains(relay)) {
      return InvalidArgumentError("auth.relay_robots: '" + relay +
                                  "' has no entry in auth.robot_tokens");
    }
  }
  return Status::Ok();
}

Result<v1::AuthOptions> EffectiveAuthOptions(const v1::AuthOptions& auth) {
  v1::AuthOptions out = auth;
  out.clear_tokens_file();
  if (auth.tokens_file().empty()) {
    RC_RETURN_IF_ERROR(ValidateAuthOptions(out));
    return out;
  }
  std::ifstream in(auth.tokens_file(), std::ios::binary);
  if (!in) return NotFoundError("cannot read auth.tokens_file " + auth.tokens_file());
  std::ostringstream text;
  text << in.rdbuf();
  v1::AuthOptions file;
  pb::TextFormat::Parser parser;
  // Never echo the file's lines: they hold secrets.
  class Quiet : public pb::io::ErrorCollector {
   public:
    void AddError(int line, pb::io::ColumnNumber, const std::string&) override {
      if (first_line < 0) first_line = line + 1;
    }
    int first_line = -1;
  } errors;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text.str(), &file)) {
    return InvalidArgumentError("auth.tokens_file " + auth.tokens_file() +
                                " is not an AuthOptions in text format (line " +
                                std::to_string(errors.first_line) + ")");
  }
  if (!file.tokens_file().empty()) {
    return InvalidArgumentError("auth.tokens_file " + auth.tokens_file() +
                                " names another tokens_file; it may hold tokens only");
  }
  for (const auto& [name, token] : file.robot_tokens()) {
    if (out.robot_tokens().contains(name)) {
      return InvalidArgumentError("auth.robot_tokens['" + name + "'] is in the config and in " +
                                  auth.tokens_file());
    }
    (*out.mutable_robot_tokens())[name] = token;
  }
  for (const auto& [name, token] : file.operator_tokens()) {
    if (out.operator_tokens().contains(name)) {
      return InvalidArgumentError("auth.operator_tokens['" + name +
                                  "'] is in the config and in " + auth.tokens_file());
    }
    (*out.mutable_operator_tokens())[name] = token;
  }
  for (const std::string& relay : file.relay_robots()) out.add_relay_robots(relay);
  RC_RETURN_IF_ERROR(ValidateAuthOptions(out).WithContext(auth.tokens_file()));
  return out;
}

Status ValidateServerOptions(const v1::ServerOptions& o) {
  if (o.listen_address().empty() || o.listen_address().find(':') == std::string::npos) {
    return InvalidArgumentError("listen_address must be host:port, got '" +
                                o.listen_address() + "'");
  }
  if (o.database_path().empty()) return InvalidArgumentError("database_path must not be empty");
  if (o.tls().cert_path().empty() != o.tls().key_path().empty()) {
    return InvalidArgumentError("tls.cert_path and tls.key_path must be set together");
  }
  RC_RETURN_IF_ERROR(ValidateAuthOptions(o.auth()));
  if (o.vision().has_feature_config()) {
    const auto& c = o.vision().feature_config();
    if (o.vision().model_path().empty()) {
      return InvalidArgumentError("vision.feature_config needs vision.model_path (the CNN it describes)");
    }
    if (!o.vision().output_layer().empty() && !c.output_layer().empty() &&
        o.vision().output_layer() != c.output_layer()) {
      return InvalidArgumentError("vision.output_layer '" + o.vision().output_layer() +
                                  "' and vision.feature_config.output_layer '" + c.output_layer() +
                                  "' disagree: set one");
    }
    v1::VisionFeatureConfig named = c;
    named.set_model_file(o.vision().model_path());
    RC_RETURN_IF_ERROR(
        categorize::FeatureConfigFromProto(named, "vision.feature_config").status());
  }
  if (o.upstream_address() == o.listen_address()) {
    return InvalidArgumentError("upstream_address is this server's own listen_address");
  }
  const auto& s = o.session_limits();
  const auto& m = o.matching();
  const auto& l = o.laser();
  const auto& v = o.vision();
  const auto& g = o.learning();
  return FirstError({
      CheckMin("compute_threads", o.compute_threads(), 0),
      CheckPositive("upstream.initial_backoff_s", o.upstream().initial_backoff_s()),
      CheckMin("upstream.max_backoff_s", o.upstream().max_backoff_s(),
               o.upstream().initial_backoff_s()),
      CheckPositive("upstream.forward_interval_s", o.upstream().forward_interval_s()),
      CheckRange("upstream.keepalive_s", o.upstream().keepalive_s(), 1e-3, kMaxKeepaliveS),
      CheckRange("upstream.keepalive_timeout_s", o.upstream().keepalive_timeout_s(), 1e-3,
                 kMaxKeepaliveS),
      CheckRange("min_ping_interval_s", o.min_ping_interval_s(), 1e-3, kMaxKeepaliveS),
      CheckMin("max_queued_tasks", o.max_queued_tasks(), 1),
      CheckPositive("default_deadline_s", o.default_deadline_s()),
      CheckMin("shutdown_grace_s", o.shutdown_grace_s(), 0),
      CheckMin("idle_memory_trim_s", o.idle_memory_trim_s(), 0),
      CheckMin("export_chunk_bytes", o.export_chunk_bytes(), 1024),
      CheckMin("max_message_bytes", static_cast<double>(o.max_message_bytes()), 1 << 20),
      CheckRange("laser_weight", o.laser_weight(), 0, 1),
      CheckMin("max_dictionary_bytes", static_cast<double>(o.max_dictionary_bytes()), 1024),
      CheckMin("session_limits.max_scans", s.max_scans(), 1),
      CheckMin("session_limits.max_images", s.max_images(), 0),
      CheckMin("session_limits.max_image_bytes", static_cast<double>(s.max_image_bytes()), 1),
      CheckMin("session_limits.max_session_bytes", static_cast<double>(s.max_session_bytes()),
               1),
      CheckMin("session_limits.max_active_sessions", s.max_active_sessions(), 1),
      CheckPositive("session_limits.idle_timeout_s", s.idle_timeout_s()),
      CheckPositive("matching.sigma_eta", m.sigma_eta()),
      CheckPositive("matching.sigma_d", m.sigma_d()),
      CheckPositive("matching.sigma_alpha", m.sigma_alpha()),
      CheckMin("matching.merge_radius", m.merge_radius(), 0),
      CheckMin("matching.cache_capacity", m.cache_capacity(), 0),
      CheckPositive("laser.fragment_length", l.fragment_length()),
      CheckPositive("laser.chain_break_jump", l.chain_break_jump()),
      CheckMin("laser.tour_length", l.tour_length(), 2),
      CheckRange("laser.node_keep_fraction", l.node_keep_fraction(), 1e-6, 1),
      CheckMin("laser.min_tour_scans", l.min_tour_scans(), 1),
      CheckMin("laser.min_parts", l.min_parts(), 0),
      CheckPositive("laser.path_break_gap_s", l.path_break_gap_s()),
      CheckLaserVote(l.vote()),
      CheckMin("vision.resize_width", v.resize_width(), 16),
      CheckRange("vision.min_diagonal_fraction", v.min_diagonal_fraction(), 0, 1),
      CheckRange("vision.min_side_ratio", v.min_side_ratio(), 0, 1),
      CheckRange("vision.max_overlap", v.max_overlap(), 0, 1),
      CheckMin("learning.batch_size", g.batch_size(), 2),
      // At least one exemplar per category.
      CheckMin("learning.max_dictionary_size", g.max_dictionary_size(),
               CategorySet::Default().size()),
      CheckMin("learning.max_laser_exemplars", g.max_laser_exemplars(),
               CategorySet::Default().size()),
      CheckRange("learning.laser_balance_std_penalty", g.laser_balance_std_penalty(), 0,
                 categorize::TrainerOptions::kMaxStdPenalty),
      CheckVisionMethod(g.vision_method()),
  });
}

namespace {

// "LINE:COLUMN" (1-based) where the config set `path` ("laser_weight",
// "learning.batch_size"); "" when it was not set in the text (a default, or
// an override such as --listen).
std::string FieldLine(const pb::TextFormat::ParseInfoTree& tree, const std::string& path) {
  const pb::Descriptor* type = v1::ServerOptions::descriptor();
  const pb::TextFormat::ParseInfoTree* node = &tree;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    const std::string name = path.substr(start, dot == std::string::npos ? std::string::npos
                                                                          : dot - start);
    const pb::FieldDescriptor* field = type->FindFieldByName(name);
    if (field == nullptr || field->is_repeated()) return "";
    if (dot == std::string::npos) {
      const pb::TextFormat::ParseLocation at = node->GetLocation(field, -1);
      if (at.line < 0) return "";
      return std::to_string(at.line + 1) + ":" + std::to_string(at.column + 1);
    }
    if (field->message_type() == nullptr) return "";
    node = node->GetTreeForNested(field, -1);
    if (node == nullptr) return "";
    type = field->message_type();
    start = dot + 1;
  }
}

}  // namespace

Result<v1::ServerOptions> ParseServerOptions(std::string_view text, std::string_view source) {
  v1::ServerOptions options;
  pb::TextFormat::Parser parser;
  CollectErrors errors(source, text);
  parser.RecordErrorsTo(&errors);
  pb::TextFormat::ParseInfoTree locations;
  parser.WriteLocationsTo(&locations);
  if (!parser.ParseFromString(std::string(text), &options)) {
    return InvalidArgumentError("invalid config: " +
                                (errors.text().empty() ? std::string(source) : errors.text()));
  }
  ApplyDefaults(&options);
  if (Status s = ValidateServerOptions(options); !s.ok()) {
    // "learning.batch_size must be …": name the line the field was set on.
    const std::string message(s.message());
    const std::string where = FieldLine(locations, message.substr(0, message.find(' ')));
    return Status(s.code(), std::string(source) + (where.empty() ? "" : ":" + where) + ": " +
                                message);
  }
  return options;
}

Result<v1::ServerOptions> LoadServerOptions(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError("cannot read config file " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return ParseServerOptions(text.str(), path.string());
}

categorize::RuntimeOptions RuntimeOptionsFrom(const v1::ServerOptions& o) {
  categorize::RuntimeOptions r;
  r.matching.sigma_eta = o.matching().sigma_eta();
  r.matching.sigma_d = o.matching().sigma_d();
  r.matching.sigma_alpha = o.matching().sigma_alpha();
  r.matching.merge_radius = o.matching().merge_radius();
  r.batch.cache_capacity = o.matching().cache_capacity();
  r.pipeline.local_map.scans_per_map = o.laser().tour_length();
  r.pipeline.lmvg.node_keep_fraction = o.laser().node_keep_fraction();
  r.pipeline.min_tour_scans = o.laser().min_tour_scans();
  r.pipeline.min_parts = o.laser().min_parts();
  r.pipeline.path_break_gap_s = o.laser().path_break_gap_s();
  // Validated by ValidateServerOptions; an unset value stays the mean.
  if (auto vote = categorize::ParseLaserVote(o.laser().vote()); vote.ok()) r.laser_vote = *vote;
  r.laser_temperature = o.laser().temperature();
  const auto use = [](bool has, bool value) {
    return !has ? categorize::LearnedUse::kIfLearned
                : (value ? categorize::LearnedUse::kRequired : categorize::LearnedUse::kOff);
  };
  r.laser_balance = use(o.laser().has_balance(), o.laser().balance());
  r.fusion_weight = use(o.fusion().has_learned_weight(), o.fusion().learned_weight());
  r.fused_balance = use(o.fusion().has_balance(), o.fusion().balance());
  r.vision.target_width = o.vision().resize_width();
  r.vision.filter.min_diagonal_fraction = o.vision().min_diagonal_fraction();
  r.vision.filter.min_side_ratio = o.vision().min_side_ratio();
  r.vision.filter.max_overlap_fraction = o.vision().max_overlap();
  if (o.vision().has_feature_config()) {
    // Validated by ValidateServerOptions.
    v1::VisionFeatureConfig named = o.vision().feature_config();
    named.set_model_file(o.vision().model_path());
    if (auto c = categorize::FeatureConfigFromProto(named, "vision.feature_config"); c.ok()) {
      r.features.dnn = *c;
    }
  }
  r.features.dnn.model_path = o.vision().model_path();
  r.features.dnn.config_path = o.vision().model_config_path();
  if (!o.vision().output_layer().empty()) r.features.dnn.output_layer = o.vision().output_layer();
  return r;
}

categorize::TrainerOptions TrainerOptionsFrom(const v1::ServerOptions& o) {
  categorize::TrainerOptions t;
  t.runtime = RuntimeOptionsFrom(o);
  // Layer 1 of a vocabulary learned from scratch (a served dictionary's
  // vocabulary keeps the layer-1 options it was learned with).
  t.vocabulary.layer1.fragment_length = o.laser().fragment_length();
  t.vocabulary.layer1.chain_break_jump = o.laser().chain_break_jump();
  t.learn_laser_weight = !o.has_laser_weight();
  if (o.has_laser_weight()) t.laser_weight = o.laser_weight();
  t.vision_batching.batch_size = o.learning().batch_size();
  t.vision_batching.seed = o.learning().seed();
  t.laser_mcabe.seed = o.learning().seed();
  t.max_vision_exemplars = o.learning().max_dictionary_size();
  t.max_laser_exemplars = o.learning().max_laser_exemplars();
  t.laser_balance_std_penalty = o.learning().laser_balance_std_penalty();
  if (auto m = categorize::ParseDictionaryMethod(o.learning().vision_method()); m.ok()) {
    t.vision_method = *m;  // checked by ValidateServerOptions
  }
  return t;
}

std::string ServerOptionsToText(const v1::ServerOptions& options) {
  v1::ServerOptions shown = options;
  // Names and roles show; secrets never do.
  // (mutable_* only where set, so an absent section stays absent.)
  if (shown.has_auth()) {
    for (auto& [name, token] : *shown.mutable_auth()->mutable_robot_tokens()) token = kRedacted;
    for (auto& [name, token] : *shown.mutable_auth()->mutable_operator_tokens()) token = kRedacted;
  }
  if (!shown.upstream().token().empty()) shown.mutable_upstream()->set_token(kRedacted);
  std::string out;
  pb::TextFormat::PrintToString(shown, &out);
  return out;
}

}  // namespace roomcat::server
