#include "server/config.h"

#include <gtest/gtest.h>

#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

TEST(ConfigTest, EmptyConfigGivesTheDocumentedDefaults) {
  auto o = ParseServerOptions("");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->listen_address(), "127.0.0.1:50051");
  EXPECT_DOUBLE_EQ(o->laser_weight(), 0.88);
  EXPECT_DOUBLE_EQ(o->matching().sigma_eta(), 0.2);
  EXPECT_DOUBLE_EQ(o->matching().sigma_d(), 0.2);
  EXPECT_DOUBLE_EQ(o->matching().sigma_alpha(), 0.35);
  EXPECT_EQ(o->laser().tour_length(), 225);
  EXPECT_EQ(o->vision().resize_width(), 500);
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
