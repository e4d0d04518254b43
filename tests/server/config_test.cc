#include "server/config.h"

#include <gtest/gtest.h>

#include <string>

#include "tests/testing/shared_data.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

TEST(ConfigTest, EmptyConfigGivesTheDocumentedDefaults) {
  auto o = ParseServerOptions("");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->listen_address(), "127.0.0.1:50051");
  EXPECT_FALSE(o->has_laser_weight()) << "unset: retrains learn w (docs/spec.md §10.1)";
  EXPECT_DOUBLE_EQ(o->matching().sigma_eta(), 0.2);
  EXPECT_DOUBLE_EQ(o->matching().sigma_d(), 0.2);
  EXPECT_DOUBLE_EQ(o->matching().sigma_alpha(), 0.35);
  EXPECT_EQ(o->laser().tour_length(), 225);
  EXPECT_EQ(o->vision().resize_width(), 500);
  EXPECT_DOUBLE_EQ(o->learning().laser_balance_std_penalty(), 2.0);
  auto penalized = ParseServerOptions("learning { laser_balance_std_penalty: 2 }");
  ASSERT_TRUE(penalized.ok()) << penalized.status().ToString();
  EXPECT_DOUBLE_EQ(penalized->learning().laser_balance_std_penalty(), 2.0);
}

TEST(ConfigTest, SetFieldsOverrideDefaults) {
  auto o = ParseServerOptions(
      "listen_address: \"0.0.0.0:0\"\n"
      "laser_weight: 0.5\n"
      "session_limits { max_images: 10 }\n"
      "auth { robot_tokens { key: \"r2d2\" value: \"s3cret\" } }\n");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->listen_address(), "0.0.0.0:0");
  EXPECT_DOUBLE_EQ(o->laser_weight(), 0.5);
  EXPECT_EQ(o->session_limits().max_images(), 10);
  EXPECT_EQ(o->session_limits().max_scans(), 20000) << "siblings keep defaults";
  EXPECT_EQ(o->auth().robot_tokens().at("r2d2"), "s3cret");
}

TEST(ConfigTest, LayerOneOptionsReachTheTrainer) {
  auto o = ParseServerOptions("laser { fragment_length: 0.2 chain_break_jump: 0.3 }");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  const categorize::TrainerOptions t = TrainerOptionsFrom(*o);
  EXPECT_DOUBLE_EQ(t.vocabulary.layer1.fragment_length, 0.2);
  EXPECT_DOUBLE_EQ(t.vocabulary.layer1.chain_break_jump, 0.3);
  auto d = ParseServerOptions("");
  ASSERT_TRUE(d.ok());
  const categorize::TrainerOptions defaults = TrainerOptionsFrom(*d);
  EXPECT_DOUBLE_EQ(defaults.vocabulary.layer1.fragment_length,
                   laser::Layer1Options{}.fragment_length);
  EXPECT_DOUBLE_EQ(defaults.vocabulary.layer1.chain_break_jump,
                   laser::Layer1Options{}.chain_break_jump);
}

TEST(ConfigTest, UnknownFieldIsAnErrorNamingFieldAndLine) {
  auto o = ParseServerOptions("laser_weight: 0.5\nlisten_adress: \"x:1\"\n", "roomcatd.conf");
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(o.status().message().find("listen_adress"), std::string::npos)
      << o.status().ToString();
  EXPECT_NE(o.status().message().find("roomcatd.conf:2:"), std::string::npos)
      << o.status().ToString();
}

TEST(ConfigTest, UnknownNestedFieldIsAnError) {
  auto o = ParseServerOptions("matching { sigma_beta: 1 }");
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.status().message().find("sigma_beta"), std::string::npos);
}

TEST(ConfigTest, WrongValueTypeIsAnError) {
  auto o = ParseServerOptions("compute_threads: \"many\"");
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.status().message().find("compute_threads"), std::string::npos)
      << o.status().ToString();
}

TEST(ConfigTest, AVisionFeatureConfigIsCheckedWhereTheConfigIsRead) {
  const std::string cnn = "vision { model_path: \"m.weights\" ";
  const std::string good =
      "feature_config { input_width: 224 input_height: 224 mean: [0, 0, 0] scale: 1 "
      "crop_mode: \"single\" }";
  struct Case {
    std::string text;
    const char* says;
  } cases[] = {
      {"vision { " + good + " }", "vision.feature_config needs vision.model_path"},
      {cnn + "output_layer: \"a\" feature_config { output_layer: \"b\" input_width: 1 "
             "input_height: 1 mean: [0, 0, 0] scale: 1 crop_mode: \"single\" } }",
       "disagree"},
      {cnn + "feature_config { input_width: 224 input_height: 224 mean: [0, 0, 0] scale: 1 "
             "crop_mode: \"five\" } }",
       "vision.feature_config crop_mode 'five'"},
      {cnn + "feature_config { input_width: 224 input_height: 224 mean: [0] scale: 1 "
             "crop_mode: \"single\" } }",
       "vision.feature_config has 1 mean values"},
  };
  for (const auto& c : cases) {
    auto o = ParseServerOptions(c.text);
    ASSERT_FALSE(o.ok()) << c.text;
    EXPECT_EQ(o.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(o.status().message().find(c.says), std::string::npos) << o.status().ToString();
  }
  auto o = ParseServerOptions(cnn + good + " }");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  const auto runtime = RuntimeOptionsFrom(*o);
  EXPECT_EQ(runtime.features.dnn.model_path, "m.weights");
  EXPECT_EQ(runtime.features.dnn.input_width, 224);
  EXPECT_DOUBLE_EQ(runtime.features.dnn.scale, 1.0);
}

TEST(ConfigTest, OutOfRangeValuesNameTheField) {
  struct Case {
    const char* text;
    const char* field;
  } cases[] = {
      {"laser_weight: 1.5", "laser_weight"},
      {"max_queued_tasks: 0", "max_queued_tasks"},
      {"matching { sigma_eta: -1 }", "matching.sigma_eta"},
      {"session_limits { max_scans: 0 }", "session_limits.max_scans"},
      {"laser { node_keep_fraction: 0 }", "laser.node_keep_fraction"},
      {"laser { vote: \"max\" }", "laser.vote must be \"mean\" (eq. 8) or \"best\", got 'max'"},
      {"listen_address: \"nocolon\"", "listen_address"},
      {"tls { cert_path: \"a.pem\" }", "tls.key_path"},
      {"learning { laser_balance_std_penalty: -1 }",
       "learning.laser_balance_std_penalty must be in [0, 100], got -1"},
      {"learning { laser_balance_std_penalty: inf }", "learning.laser_balance_std_penalty"},
      {"learning { laser_balance_std_penalty: nan }", "learning.laser_balance_std_penalty"},
      {"upstream { keepalive_s: 0 }", "upstream.keepalive_s must be in [0.001, 86400], got 0"},
      {"upstream { keepalive_timeout_s: 1e9 }", "upstream.keepalive_timeout_s"},
      {"min_ping_interval_s: -1", "min_ping_interval_s"},
  };
  for (const Case& c : cases) {
    auto o = ParseServerOptions(c.text);
    ASSERT_FALSE(o.ok()) << c.text;
    EXPECT_NE(o.status().message().find(c.field), std::string::npos)
        << c.text << " -> " << o.status().ToString();
  }
}

TEST(ConfigTest, TheLaserVoteIsTheMeanUnlessBestIsAskedFor) {
  auto by_default = ParseServerOptions("");
  ASSERT_TRUE(by_default.ok()) << by_default.status().ToString();
  EXPECT_EQ(by_default->laser().vote(), "mean");
  EXPECT_EQ(RuntimeOptionsFrom(*by_default).laser_vote, categorize::LaserVote::kMean);
  auto best = ParseServerOptions("laser { vote: \"best\" }");
  ASSERT_TRUE(best.ok()) << best.status().ToString();
  EXPECT_EQ(RuntimeOptionsFrom(*best).laser_vote, categorize::LaserVote::kBest);
  EXPECT_FALSE(by_default->laser().temperature()) << "eq. (8) without τ is the default";
  EXPECT_FALSE(RuntimeOptionsFrom(*by_default).laser_temperature);
  auto tempered = ParseServerOptions("laser { vote: \"best\" temperature: true }");
  ASSERT_TRUE(tempered.ok()) << tempered.status().ToString();
  EXPECT_TRUE(RuntimeOptionsFrom(*tempered).laser_temperature);
  auto bad = ParseServerOptions("laser { temperature: 3 }");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("temperature"), std::string::npos) << bad.status().message();
  // The balance and the learned fusion are used when the dictionary has
  // them (unset), required (true) or off (false).
  EXPECT_FALSE(by_default->laser().has_balance()) << "unset means: when the dictionary has it";
  EXPECT_EQ(RuntimeOptionsFrom(*by_default).laser_balance, categorize::LearnedUse::kIfLearned);
  EXPECT_EQ(RuntimeOptionsFrom(*by_default).fusion_weight, categorize::LearnedUse::kIfLearned);
  EXPECT_EQ(RuntimeOptionsFrom(*by_default).fused_balance, categorize::LearnedUse::kIfLearned);
  auto balanced = ParseServerOptions("laser { balance: true }");
  ASSERT_TRUE(balanced.ok()) << balanced.status().ToString();
  EXPECT_EQ(RuntimeOptionsFrom(*balanced).laser_balance, categorize::LearnedUse::kRequired);
  auto paper = ParseServerOptions(
      "laser { balance: false } fusion { learned_weight: false balance: false }");
  ASSERT_TRUE(paper.ok()) << paper.status().ToString();
  EXPECT_EQ(RuntimeOptionsFrom(*paper).laser_balance, categorize::LearnedUse::kOff);
  EXPECT_EQ(RuntimeOptionsFrom(*paper).fusion_weight, categorize::LearnedUse::kOff);
  EXPECT_EQ(RuntimeOptionsFrom(*paper).fused_balance, categorize::LearnedUse::kOff);
  auto bad_balance = ParseServerOptions("laser { balance: \"yes\" }");
  ASSERT_FALSE(bad_balance.ok());
  EXPECT_NE(bad_balance.status().message().find("balance"), std::string::npos)
      << bad_balance.status().message();
}

TEST(ConfigTest, EveryLearningFieldReachesTheTrainer) {
  auto o = ParseServerOptions(
      "laser_weight: 0.7 laser { tour_length: 150 balance: true } "
      "learning { batch_size: 1234 seed: 9 max_dictionary_size: 3210 max_laser_exemplars: 77 "
      "laser_balance_std_penalty: 2.5 vision_method: \"mcabe\" }");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  const categorize::TrainerOptions t = TrainerOptionsFrom(*o);
  EXPECT_EQ(t.vision_method, categorize::DictionaryMethod::kMcabe);
  EXPECT_EQ(TrainerOptionsFrom(*ParseServerOptions("")).vision_method,
            categorize::DictionaryMethod::kGreedy);
  // Affinity Propagation has no incremental mode, and a server retrains
  // incrementally: refused, naming the field.
  for (const char* bad : {"ap", "kmeans", ""}) {
    auto refused = ParseServerOptions(std::string("learning { vision_method: \"") + bad + "\" }");
    ASSERT_FALSE(refused.ok()) << bad;
    EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(refused.status().message().find("learning.vision_method"), std::string::npos)
        << refused.status().message();
  }
  EXPECT_DOUBLE_EQ(t.laser_weight, 0.7);
  EXPECT_EQ(t.runtime.pipeline.local_map.scans_per_map, 150);
  EXPECT_EQ(t.runtime.laser_balance, categorize::LearnedUse::kRequired);
  EXPECT_FALSE(t.learn_laser_weight) << "a configured laser_weight fixes w";
  EXPECT_TRUE(TrainerOptionsFrom(*ParseServerOptions("")).learn_laser_weight);
  EXPECT_DOUBLE_EQ(TrainerOptionsFrom(*ParseServerOptions("")).laser_balance_std_penalty, 2);
  EXPECT_EQ(t.vision_batching.batch_size, 1234);
  EXPECT_EQ(t.vision_batching.seed, 9u);
  EXPECT_EQ(t.laser_mcabe.seed, 9u);
  EXPECT_EQ(t.max_vision_exemplars, 3210);
  EXPECT_EQ(t.max_laser_exemplars, 77);
  EXPECT_DOUBLE_EQ(t.laser_balance_std_penalty, 2.5);
  EXPECT_TRUE(t.Validate().ok()) << t.Validate().ToString();
  // The defaults give the trainer's own defaults where the config documents them.
  auto d = ParseServerOptions("");
  ASSERT_TRUE(d.ok());
  const categorize::TrainerOptions td = TrainerOptionsFrom(*d);
  EXPECT_DOUBLE_EQ(td.laser_balance_std_penalty, categorize::TrainerOptions().laser_balance_std_penalty);
  EXPECT_TRUE(td.learn_laser_weight);
  EXPECT_DOUBLE_EQ(td.laser_weight, categorize::TrainerOptions().laser_weight);
  EXPECT_TRUE(td.Validate().ok()) << td.Validate().ToString();
}

// What deploy/ ships must be what roomcatd accepts: the example file and the
// fleet's two configs (deploy/k8s/*.conf, the ConfigMap of the Kubernetes
// manifests and the configs of deploy/compose.yaml; a bad field there would
// crash-loop every pod and container).
TEST(ConfigTest, TheShippedConfigsParse) {
  const auto deploy = roomcat::testing::SourceDir() / "deploy";
  auto example = LoadServerOptions((deploy / "roomcatd.conf").string());
  EXPECT_TRUE(example.ok()) << example.status().ToString();
  auto registry = LoadServerOptions((deploy / "k8s" / "registry.conf").string());
  ASSERT_TRUE(registry.ok()) << registry.status().ToString();
  EXPECT_TRUE(registry->upstream_address().empty()) << "the registry follows no one";
  auto replica = LoadServerOptions((deploy / "k8s" / "replica.conf").string());
  ASSERT_TRUE(replica.ok()) << replica.status().ToString();
  EXPECT_FALSE(replica->upstream_address().empty()) << "a replica must follow the registry";
}

TEST(ConfigTest, MissingFileIsNotFound) {
  auto o = LoadServerOptions("/nonexistent/roomcatd.conf");
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.status().code(), StatusCode::kNotFound);
  EXPECT_NE(o.status().message().find("/nonexistent/roomcatd.conf"), std::string::npos);
}

TEST(ConfigTest, PrintedConfigParsesBackIdentically) {
  auto o = ParseServerOptions("laser_weight: 0.7");
  ASSERT_TRUE(o.ok());
  auto again = ParseServerOptions(ServerOptionsToText(*o));
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->SerializeAsString(), o->SerializeAsString());
}

}  // namespace
}  // namespace roomcat::server

namespace roomcat::server {
namespace {

// README: "config: unknown field, wrong type, out-of-range value → file,
// line, field" — the range check names the line too.
TEST(ConfigTest, AnOutOfRangeValueNamesItsFileLineAndField) {
  auto top = ParseServerOptions("listen_address: \"127.0.0.1:0\"\nlaser_weight: 1.5\n", "r.conf");
  ASSERT_FALSE(top.ok());
  EXPECT_NE(top.status().message().find("r.conf:2:1: laser_weight must be in [0, 1]"),
            std::string::npos)
      << top.status().message();
  auto nested = ParseServerOptions("session_limits {\n  max_scans: 0\n}\n", "r.conf");
  ASSERT_FALSE(nested.ok());
  EXPECT_NE(nested.status().message().find("r.conf:2:3: session_limits.max_scans"),
            std::string::npos)
      << nested.status().message();
}

}  // namespace
}  // namespace roomcat::server
