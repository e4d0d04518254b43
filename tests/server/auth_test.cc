// Per-robot bearer tokens (SPEC §12): every RoomCategorizer call is checked,
// a robot may only speak for itself, health stays open for probes, and a
// refused call stores nothing.

#include <fstream>

#include <gtest/gtest.h>

#include "client/roomcat_client.h"
#include "server/config.h"
#include "server/server.h"
#include "tests/server/server_testing.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

using ::grpc::health::v1::HealthCheckResponse;
using ::roomcat::testing::TempDir;

std::unique_ptr<RoomcatServer> StartWithTokens(const TempDir& dir) {
  auto o = ParseServerOptions(
      "listen_address: \"127.0.0.1:0\"\ncompute_threads: 1\n"
      "auth { robot_tokens { key: \"robot-a\" value: \"secret-a\" }\n"
      "       robot_tokens { key: \"robot-b\" value: \"secret-b\" } }\n");
  EXPECT_TRUE(o.ok()) << o.status().ToString();
  o->set_database_path((dir / "roomcat.db").string());
  auto server = RoomcatServer::Start(*o);
  EXPECT_TRUE(server.ok()) << server.status().ToString();
  return std::move(*server);
}

client::RoomcatClient ClientWithToken(RoomcatServer* server, const std::string& token) {
  return client::RoomcatClient(server->InProcessChannel(), {.deadline_s = 10, .token = token});
}

// A labelled session that stops after `start`: enough to reach the check.
v1::RecordedSession SessionFor(const std::string& robot) {
  v1::RecordedSession s;
  s.mutable_start()->set_robot_id(robot);
  s.mutable_start()->set_session_id(robot + "-room");
  s.mutable_start()->set_category("kitchen");
  return s;
}

TEST(AuthTest, CallsWithoutAValidTokenAreUnauthenticated) {
  TempDir dir;
  auto server = StartWithTokens(dir);
  auto anonymous = ClientWithToken(server.get(), "");
  auto r = anonymous.ListDictionaries();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kUnauthenticated) << r.status().ToString();
  EXPECT_NE(r.status().message().find("Bearer"), std::string::npos) << r.status().ToString();

  auto wrong = ClientWithToken(server.get(), "secret-c");
  auto info = wrong.GetServerInfo();
  ASSERT_FALSE(info.ok());
  EXPECT_EQ(info.status().code(), StatusCode::kUnauthenticated);
  // The message never echoes what was sent.
  EXPECT_EQ(info.status().message().find("secret-c"), std::string::npos) << info.status().ToString();

  // Streaming calls are refused the same way.
  auto watched = wrong.WatchDictionaries(true, [](const v1::DictionaryEvent&) { return false; });
  EXPECT_EQ(watched.code(), StatusCode::kUnauthenticated) << watched.ToString();
  auto upload = wrong.UploadSession(SessionFor("robot-a"));
  ASSERT_FALSE(upload.ok());
  EXPECT_EQ(upload.status().code(), StatusCode::kUnauthenticated);
}

TEST(AuthTest, AValidTokenIsAcceptedAndHealthNeedsNone) {
  TempDir dir;
  auto server = StartWithTokens(dir);
  auto robot_a = ClientWithToken(server.get(), "secret-a");
  auto list = robot_a.ListDictionaries();
  EXPECT_TRUE(list.ok()) << list.status().ToString();
  // Health probes (load balancers, kubelet) carry no secrets.
  auto anonymous = ClientWithToken(server.get(), "");
  auto health = anonymous.Health();
  ASSERT_TRUE(health.ok()) << health.status().ToString();
  EXPECT_EQ(health->server, HealthCheckResponse::SERVING);
  EXPECT_NE(health->info_error.find("robot token"), std::string::npos) << health->info_error;
}

TEST(AuthTest, ARobotCannotSpeakForAnother) {
  TempDir dir;
  auto server = StartWithTokens(dir);
  auto robot_a = ClientWithToken(server.get(), "secret-a");
  auto upload = robot_a.UploadSession(SessionFor("robot-b"));
  ASSERT_FALSE(upload.ok());
  EXPECT_EQ(upload.status().code(), StatusCode::kPermissionDenied) << upload.status().ToString();
  EXPECT_NE(upload.status().message().find("robot-b"), std::string::npos);

  auto categorized = robot_a.Categorize(SessionFor("robot-b"));
  ASSERT_FALSE(categorized.ok());
  // No dictionary is active, which is checked first; with one active the
  // robot check answers. Either way nothing ran for robot-b.
  EXPECT_NE(categorized.status().code(), StatusCode::kOk);

  // Its own session passes the check (and is refused later for being empty:
  // no scans, no images).
  auto own = robot_a.UploadSession(SessionFor("robot-a"));
  ASSERT_FALSE(own.ok());
  EXPECT_NE(own.status().code(), StatusCode::kPermissionDenied) << own.status().ToString();
  EXPECT_EQ(own.status().code(), StatusCode::kInvalidArgument) << own.status().ToString();
  EXPECT_NE(own.status().message().find("no scans and no images"), std::string::npos);
}

std::unique_ptr<RoomcatServer> StartWithRoles(const TempDir& dir, const std::string& extra = "") {
  auto o = ParseServerOptions(
      "listen_address: \"127.0.0.1:0\"\ncompute_threads: 1\n"
      "auth { robot_tokens { key: \"robot-a\" value: \"secret-a\" }\n"
      "       robot_tokens { key: \"replica-1\" value: \"secret-r\" }\n"
      "       relay_robots: \"replica-1\"\n"
      "       operator_tokens { key: \"ops\" value: \"secret-o\" }\n" +
      extra + " }\n");
  EXPECT_TRUE(o.ok()) << o.status().ToString();
  o->set_database_path((dir / "roomcat.db").string());
  auto server = RoomcatServer::Start(*o);
  EXPECT_TRUE(server.ok()) << server.status().ToString();
  return server.ok() ? std::move(*server) : nullptr;
}

TEST(AuthTest, OnlyOperatorsImportActivateAndRetrainAndRobotsDoNotExport) {
  TempDir dir;
  auto server = StartWithRoles(dir);
  ASSERT_NE(server, nullptr);
  auto robot = ClientWithToken(server.get(), "secret-a");
  auto relay = ClientWithToken(server.get(), "secret-r");
  auto ops = ClientWithToken(server.get(), "secret-o");
  const std::string bytes = servertest::DictionaryBytes(6);
  for (auto* c : {&robot, &relay}) {
    auto imported = c->ImportDictionary(bytes, {});
    ASSERT_FALSE(imported.ok());
    EXPECT_EQ(imported.status().code(), StatusCode::kPermissionDenied)
        << imported.status().ToString();
    EXPECT_NE(imported.status().message().find("operator token"), std::string::npos)
        << imported.status().ToString();
  }
  EXPECT_EQ(ops.ListDictionaries()->dictionaries_size(), 0) << "the refused imports stored nothing";
  auto v1 = ops.ImportDictionary(bytes, {});
  ASSERT_TRUE(v1.ok()) << v1.status().ToString();
  EXPECT_EQ(robot.ActivateDictionary("v1").status().code(), StatusCode::kPermissionDenied);
  EXPECT_EQ(relay.ActivateDictionary("v1").status().code(), StatusCode::kPermissionDenied);
  EXPECT_EQ(ops.ListDictionaries()->active_version(), "") << "nothing was activated";
  EXPECT_TRUE(ops.ActivateDictionary("v1").ok());
  EXPECT_EQ(robot.Retrain({}).status().code(), StatusCode::kPermissionDenied);
  // Followers export from their upstream with a relay token; robots may not.
  EXPECT_EQ(robot.ExportDictionary("v1").status().code(), StatusCode::kPermissionDenied);
  EXPECT_TRUE(relay.ExportDictionary("v1").ok());
  EXPECT_TRUE(ops.ExportDictionary("v1").ok());
  // Robots still read what they need.
  EXPECT_TRUE(robot.ListDictionaries().ok());
  EXPECT_TRUE(robot.GetDictionary("v1").ok());
}

TEST(AuthTest, AnEmptyRobotIdIsBadInputForEveryCall) {
  TempDir dir;
  auto server = StartWithTokens(dir);
  auto robot_a = ClientWithToken(server.get(), "secret-a");
  for (const auto& status : {robot_a.Categorize(SessionFor("")).status(),
                             robot_a.UploadSession(SessionFor("")).status()}) {
    EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << status.ToString();
    EXPECT_NE(status.message().find("robot_id is empty"), std::string::npos) << status.ToString();
  }
}

TEST(AuthTest, TokensCanComeFromAFile) {
  TempDir dir;
  {
    std::ofstream f(dir / "tokens.txt");
    f << "robot_tokens { key: \"robot-f\" value: \"secret-f\" }\n";
  }
  auto server = StartWithRoles(dir, "tokens_file: \"" + (dir / "tokens.txt").string() + "\"");
  ASSERT_NE(server, nullptr);
  EXPECT_TRUE(ClientWithToken(server.get(), "secret-f").ListDictionaries().ok());
  EXPECT_TRUE(ClientWithToken(server.get(), "secret-a").ListDictionaries().ok());
  EXPECT_EQ(ClientWithToken(server.get(), "secret-f").ImportDictionary("x", {}).status().code(),
            StatusCode::kPermissionDenied);
}

TEST(AuthTest, AMissingOrMalformedTokensFileStopsTheServerWithoutQuotingIt) {
  TempDir dir;
  auto o = ParseServerOptions("listen_address: \"127.0.0.1:0\"\n"
                              "auth { tokens_file: \"" + (dir / "none.txt").string() + "\" }\n");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  o->set_database_path((dir / "roomcat.db").string());
  auto missing = RoomcatServer::Start(*o);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(StartFailureExitCode(missing.status()), 2) << missing.status().ToString();
  EXPECT_NE(missing.status().message().find("none.txt"), std::string::npos);
  std::ofstream(dir / "none.txt") << "robot_tokens { key: \"r\" value: \"leaked-secret\" ";
  auto malformed = RoomcatServer::Start(*o);
  ASSERT_FALSE(malformed.ok());
  EXPECT_EQ(StartFailureExitCode(malformed.status()), 2);
  EXPECT_EQ(malformed.status().message().find("leaked-secret"), std::string::npos)
      << malformed.status().ToString();
}

TEST(AuthTest, PrintedConfigRedactsEveryToken) {
  auto o = ParseServerOptions(
      "auth { robot_tokens { key: \"robot-a\" value: \"secret-a\" }\n"
      "       operator_tokens { key: \"ops\" value: \"secret-o\" } }\n"
      "upstream_address: \"up:50051\" upstream { token: \"secret-u\" }\n");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  const std::string text = ServerOptionsToText(*o);
  for (const char* secret : {"secret-a", "secret-o", "secret-u"}) {
    EXPECT_EQ(text.find(secret), std::string::npos) << text;
  }
  EXPECT_NE(text.find("robot-a"), std::string::npos) << "names still show: " << text;
  EXPECT_NE(text.find(kRedacted), std::string::npos) << text;
}

TEST(AuthTest, ARobotAndAnOperatorSharingATokenIsAConfigError) {
  auto o = ParseServerOptions(
      "auth { robot_tokens { key: \"robot-a\" value: \"same\" }\n"
      "       operator_tokens { key: \"ops\" value: \"same\" } }\n");
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.status().message().find("share a token"), std::string::npos) << o.status().ToString();
}

TEST(AuthTest, TwoRobotsSharingATokenIsAConfigError) {
  auto o = ParseServerOptions(
      "auth { robot_tokens { key: \"robot-a\" value: \"same\" }\n"
      "       robot_tokens { key: \"robot-b\" value: \"same\" } }\n");
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(o.status().message().find("share a token"), std::string::npos) << o.status().ToString();
}

}  // namespace
}  // namespace roomcat::server
