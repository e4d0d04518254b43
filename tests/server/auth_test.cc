// Per-robot bearer tokens (SPEC §12): every RoomCategorizer call is checked,
// a robot may only speak for itself, health stays open for probes, and a
// refused call stores nothing.

#include <gtest/gtest.h>

#include "client/roomcat_client.h"
#include "server/config.h"
#include "server/server.h"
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
