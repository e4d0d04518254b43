// One source of defaults (issue 30 item 3): the default each field of
// proto/roomcat/v1/options.proto documents is the one ApplyDefaults sets, and
// the core's options structs hold the same values the server's config maps
// onto them. A default changed in one place and not the others fails here.

#include <gtest/gtest.h>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "core/categorize/model.h"
#include "core/categorize/trainer.h"
#include "core/laser/layer1.h"
#include "server/config.h"
#include "tests/testing/shared_data.h"

namespace roomcat::server {
namespace {

namespace pb = google::protobuf;

// A documented default: a number (also "1/3", "16 MiB"), a quoted string or
// a bool.
struct Documented {
  std::string text;  // as written
  std::string field;  // "laser.tour_length"
};

// Optional fields whose unset state means something of its own (their
// comments say so), so ApplyDefaults must leave them unset.
const std::set<std::string> kUnsetMeansSomething = {
    "laser_weight", "laser.balance", "fusion.learned_weight", "fusion.balance"};

// message type name -> its field path in ServerOptions ("" for ServerOptions).
std::map<std::string, std::string> PathsOfMessages() {
  std::map<std::string, std::string> out = {{"ServerOptions", ""}};
  const pb::Descriptor* d = v1::ServerOptions::descriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    if (f->message_type() != nullptr && !f->is_map())
      out[std::string(f->message_type()->name())] = std::string(f->name()) + ".";
  }
  return out;
}

// Every `optional` scalar field of options.proto with the default its
// comments give (on its line, or in the comment block above it).
std::vector<Documented> DocumentedDefaults(std::vector<std::string>* undocumented) {
  std::ifstream in(testing::SourceDir() / "proto/roomcat/v1/options.proto");
  EXPECT_TRUE(in.good()) << "options.proto not found under the source dir";
  const auto paths = PathsOfMessages();
  const std::regex message_re(R"(^message (\w+) \{)");
  const std::regex field_re(R"(^\s*optional \w+ (\w+) = \d+;(.*)$)");
  // "default 0.2", "default \"roomcat.db\"", "Default 2", "\"mean\" (default", "(default false".
  const std::regex inline_re(R"([Dd]efault (\"[^\"]*\"|[-0-9.]+/[0-9.]+|[-0-9.]+ [KMG]iB|[-0-9.]+|true|false))");
  const std::regex quoted_first_re(R"(\"([^\"]*)\" \(default)");
  std::vector<Documented> out;
  std::string line, message, comment;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, message_re)) {
      message = m[1];
      comment.clear();
      continue;
    }
    const auto slash = line.find("//");
    if (slash != std::string::npos && line.find_first_not_of(" ") == slash) {
      comment += line.substr(slash + 2) + " ";
      continue;
    }
    if (std::regex_search(line, m, field_re)) {
      const std::string field = paths.at(message) + std::string(m[1]);
      const std::string doc = std::string(m[2]) + " " + comment;
      std::smatch d;
      if (std::regex_search(doc, d, quoted_first_re)) {
        out.push_back({"\"" + std::string(d[1]) + "\"", field});
      } else if (std::regex_search(doc, d, inline_re)) {
        out.push_back({d[1], field});
      } else if (!kUnsetMeansSomething.count(field)) {
        undocumented->push_back(field);
      }
    }
    comment.clear();
  }
  return out;
}

double NumberOf(std::string text) {
  double scale = 1;
  for (const auto& [unit, s] : {std::pair{" KiB", 1024.0}, {" MiB", 1024.0 * 1024},
                                {" GiB", 1024.0 * 1024 * 1024}}) {
    const auto at = text.find(unit);
    if (at != std::string::npos) {
      text = text.substr(0, at);
      scale = s;
    }
  }
  const auto slash = text.find('/');
  if (slash != std::string::npos)
    return std::stod(text.substr(0, slash)) / std::stod(text.substr(slash + 1)) * scale;
  return std::stod(text) * scale;
}

// The field at `path` of `o`, or nullptr (and its message in *owner).
const pb::FieldDescriptor* Find(const pb::Message& o, const std::string& path,
                                const pb::Message** owner) {
  const pb::Message* at = &o;
  std::string rest = path;
  for (auto dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
    const pb::FieldDescriptor* f = at->GetDescriptor()->FindFieldByName(rest.substr(0, dot));
    if (f == nullptr) return nullptr;
    at = &at->GetReflection()->GetMessage(*at, f);
    rest = rest.substr(dot + 1);
  }
  *owner = at;
  return at->GetDescriptor()->FindFieldByName(rest);
}

TEST(OptionsDefaultsTest, EveryDocumentedDefaultIsTheOneApplyDefaultsSets) {
  std::vector<std::string> undocumented;
  const std::vector<Documented> documented = DocumentedDefaults(&undocumented);
  EXPECT_GE(documented.size(), 40u) << "the proto's comments were not read";
  EXPECT_TRUE(undocumented.empty()) << "optional fields without a documented default: "
                                    << ::testing::PrintToString(undocumented);
  v1::ServerOptions o;
  ApplyDefaults(&o);
  for (const Documented& d : documented) {
    const pb::Message* owner = nullptr;
    const pb::FieldDescriptor* f = Find(o, d.field, &owner);
    ASSERT_NE(f, nullptr) << d.field;
    const pb::Reflection* r = owner->GetReflection();
    EXPECT_TRUE(r->HasField(*owner, f)) << d.field << " documents a default ApplyDefaults does not set";
    switch (f->cpp_type()) {
      case pb::FieldDescriptor::CPPTYPE_STRING:
        EXPECT_EQ("\"" + r->GetString(*owner, f) + "\"", d.text) << d.field;
        break;
      case pb::FieldDescriptor::CPPTYPE_BOOL:
        EXPECT_EQ(r->GetBool(*owner, f) ? "true" : "false", d.text) << d.field;
        break;
      case pb::FieldDescriptor::CPPTYPE_DOUBLE:
        EXPECT_NEAR(r->GetDouble(*owner, f), NumberOf(d.text), 1e-12) << d.field;
        break;
      case pb::FieldDescriptor::CPPTYPE_INT32:
        EXPECT_EQ(r->GetInt32(*owner, f), NumberOf(d.text)) << d.field;
        break;
      case pb::FieldDescriptor::CPPTYPE_INT64:
        EXPECT_EQ(r->GetInt64(*owner, f), NumberOf(d.text)) << d.field;
        break;
      case pb::FieldDescriptor::CPPTYPE_UINT32:
        EXPECT_EQ(r->GetUInt32(*owner, f), NumberOf(d.text)) << d.field;
        break;
      case pb::FieldDescriptor::CPPTYPE_UINT64:
        EXPECT_EQ(r->GetUInt64(*owner, f), NumberOf(d.text)) << d.field;
        break;
      default:
        ADD_FAILURE() << d.field << ": a type this test does not read";
    }
  }
  for (const std::string& field : kUnsetMeansSomething) {
    const pb::Message* owner = nullptr;
    const pb::FieldDescriptor* f = Find(o, field, &owner);
    ASSERT_NE(f, nullptr) << field;
    EXPECT_FALSE(owner->GetReflection()->HasField(*owner, f)) << field << " must stay unset";
  }
}

TEST(OptionsDefaultsTest, TheCoreStructsHoldTheServerDefaults) {
  v1::ServerOptions o;
  ApplyDefaults(&o);
  const categorize::RuntimeOptions core_runtime;
  const categorize::RuntimeOptions served = RuntimeOptionsFrom(o);
  EXPECT_EQ(served.matching.sigma_eta, core_runtime.matching.sigma_eta);
  EXPECT_EQ(served.matching.sigma_d, core_runtime.matching.sigma_d);
  EXPECT_EQ(served.matching.sigma_alpha, core_runtime.matching.sigma_alpha);
  EXPECT_EQ(served.matching.merge_radius, core_runtime.matching.merge_radius);
  EXPECT_EQ(served.pipeline.local_map.scans_per_map, core_runtime.pipeline.local_map.scans_per_map);
  EXPECT_EQ(served.pipeline.lmvg.node_keep_fraction, core_runtime.pipeline.lmvg.node_keep_fraction);
  EXPECT_EQ(served.pipeline.min_tour_scans, core_runtime.pipeline.min_tour_scans);
  EXPECT_EQ(served.pipeline.min_parts, core_runtime.pipeline.min_parts);
  EXPECT_EQ(served.laser_vote, core_runtime.laser_vote);
  EXPECT_EQ(served.laser_temperature, core_runtime.laser_temperature);
  EXPECT_EQ(served.laser_balance, core_runtime.laser_balance);
  EXPECT_EQ(served.fusion_weight, core_runtime.fusion_weight);
  EXPECT_EQ(served.fused_balance, core_runtime.fused_balance);
  EXPECT_EQ(served.vision.target_width, core_runtime.vision.target_width);
  EXPECT_EQ(served.vision.filter.min_diagonal_fraction,
            core_runtime.vision.filter.min_diagonal_fraction);
  EXPECT_EQ(served.vision.filter.min_side_ratio, core_runtime.vision.filter.min_side_ratio);
  EXPECT_EQ(served.vision.filter.max_overlap_fraction,
            core_runtime.vision.filter.max_overlap_fraction);

  const categorize::TrainerOptions core_trainer;
  const categorize::TrainerOptions trained = TrainerOptionsFrom(o);
  EXPECT_EQ(trained.learn_laser_weight, core_trainer.learn_laser_weight);
  EXPECT_EQ(trained.laser_weight, core_trainer.laser_weight);
  EXPECT_EQ(trained.vision_batching.batch_size, core_trainer.vision_batching.batch_size);
  EXPECT_EQ(trained.vision_batching.seed, core_trainer.vision_batching.seed);
  EXPECT_EQ(trained.laser_mcabe.seed, core_trainer.laser_mcabe.seed);
  EXPECT_EQ(trained.max_vision_exemplars, core_trainer.max_vision_exemplars);
  EXPECT_EQ(trained.max_laser_exemplars, core_trainer.max_laser_exemplars);
  EXPECT_EQ(trained.laser_balance_std_penalty, core_trainer.laser_balance_std_penalty);
  EXPECT_EQ(trained.vision_method, core_trainer.vision_method);

  // Documented in the config but held by the vocabulary (the dictionary's),
  // not by RuntimeOptions: the same values as laser::Layer1Options.
  const laser::Layer1Options layer1;
  EXPECT_EQ(o.laser().fragment_length(), layer1.fragment_length);
  EXPECT_EQ(o.laser().chain_break_jump(), layer1.chain_break_jump);
}

}  // namespace
}  // namespace roomcat::server
