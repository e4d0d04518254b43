#include "server/server.h"

#include <gtest/gtest.h>

#include "client/roomcat_client.h"
#include "server/config.h"
#include "storage/schema.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

using ::grpc::health::v1::HealthCheckResponse;
using ::roomcat::testing::TempDir;

v1::ServerOptions TestOptions(const TempDir& dir) {
  auto o = ParseServerOptions("listen_address: \"127.0.0.1:0\"\ncompute_threads: 2\n");
  EXPECT_TRUE(o.ok());
  o->set_database_path((dir / "roomcat.db").string());
  return *o;
}

TEST(ServerTest, AnswersHealthInProcess) {
  TempDir dir;
  auto server = RoomcatServer::Start(TestOptions(dir));
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  EXPECT_GT((*server)->port(), 0) << "port 0 must resolve to the chosen port";
  client::RoomcatClient client((*server)->InProcessChannel(), {.deadline_s = 5});
  auto health = client.Health();
  ASSERT_TRUE(health.ok()) << health.status().ToString();
  EXPECT_EQ(health->server, HealthCheckResponse::SERVING);
  EXPECT_EQ(health->categorizer, HealthCheckResponse::NOT_SERVING)
      << "not ready to categorize without an active dictionary";
  EXPECT_EQ(health->info.compute_threads(), 2);
  EXPECT_TRUE(health->info.active_dictionary().empty());
}

TEST(ServerTest, AnswersHealthOverTcpOnAnEphemeralPort) {
  TempDir dir;
  auto server = RoomcatServer::Start(TestOptions(dir));
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  auto client = client::RoomcatClient::Connect({.address = (*server)->address(), .deadline_s = 5});
  ASSERT_TRUE(client.ok());
  auto health = (*client)->Health();
  ASSERT_TRUE(health.ok()) << health.status().ToString();
  EXPECT_EQ(health->server, HealthCheckResponse::SERVING);
}

TEST(ServerTest, CategorizeWithoutADictionaryIsAFailedPrecondition) {
  TempDir dir;
  auto server = RoomcatServer::Start(TestOptions(dir));
  ASSERT_TRUE(server.ok());
  auto stub = v1::RoomCategorizer::NewStub((*server)->InProcessChannel());
  grpc::ClientContext ctx;
  v1::Categorization response;
  const grpc::Status s = stub->Categorize(&ctx, {}, &response);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(s.error_message().find("no dictionary is active"), std::string::npos)
      << s.error_message();
}

TEST(ServerTest, ServerInfoListsEveryRpcOnce) {
  TempDir dir;
  auto server = RoomcatServer::Start(TestOptions(dir));
  ASSERT_TRUE(server.ok());
  client::RoomcatClient client((*server)->InProcessChannel(), {.deadline_s = 5});
  auto info = client.GetServerInfo();
  ASSERT_TRUE(info.ok());
  const auto* service = google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(
      v1::RoomCategorizer::service_full_name());
  ASSERT_NE(service, nullptr);
  EXPECT_EQ(info->live_rpcs_size() + info->unimplemented_rpcs_size(), service->method_count());
  for (int i = 0; i < service->method_count(); ++i) {
    const std::string& name = service->method(i)->name();
    const bool listed =
        std::count(info->live_rpcs().begin(), info->live_rpcs().end(), name) +
            std::count(info->unimplemented_rpcs().begin(), info->unimplemented_rpcs().end(),
                       name) ==
        1;
    EXPECT_TRUE(listed) << name;
  }
}

TEST(ServerTest, RefusesToStartOnATooNewDatabase) {
  TempDir dir;
  {
    auto db = storage::OpenRoomcatDatabase(dir / "roomcat.db");
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE((*db)->Execute("UPDATE meta SET value='99' WHERE key IN "
                               "('schema_version','compatible_version')")
                    .ok());
  }
  auto server = RoomcatServer::Start(TestOptions(dir));
  ASSERT_FALSE(server.ok());
  EXPECT_EQ(server.status().code(), StatusCode::kFailedPrecondition)
      << server.status().ToString();
  EXPECT_EQ(StartFailureExitCode(server.status()), 2) << "a restart cannot fix it";
}

TEST(ServerTest, RefusesAnAddressInUse) {
  TempDir dir1, dir2;
  auto first = RoomcatServer::Start(TestOptions(dir1));
  ASSERT_TRUE(first.ok());
  auto o = TestOptions(dir2);
  o.set_listen_address((*first)->address());
  auto second = RoomcatServer::Start(o);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find((*first)->address()), std::string::npos)
      << second.status().ToString();
  EXPECT_EQ(StartFailureExitCode(second.status()), 1) << "the port may be free after a restart";
}

TEST(ServerTest, OnlyFailuresThatARestartCannotFixExitWithTwo) {
  EXPECT_EQ(StartFailureExitCode(InvalidArgumentError("bad config")), 2);
  EXPECT_EQ(StartFailureExitCode(NotFoundError("cannot read tls cert")), 2);
  EXPECT_EQ(StartFailureExitCode(FailedPreconditionError("dictionary v1 cannot be activated")), 2);
  EXPECT_EQ(StartFailureExitCode(UnavailableError("cannot listen")), 1);
  EXPECT_EQ(StartFailureExitCode(InternalError("disk")), 1);
  EXPECT_EQ(StartFailureExitCode(Status(StatusCode::kResourceExhausted, "fds")), 1);
}

TEST(ServerTest, ShutdownStopsServingAndIsIdempotent) {
  TempDir dir;
  auto server = RoomcatServer::Start(TestOptions(dir));
  ASSERT_TRUE(server.ok());
  const std::string address = (*server)->address();
  (*server)->Shutdown();
  (*server)->Shutdown();
  (*server)->Wait();
  auto client = client::RoomcatClient::Connect({.address = address, .deadline_s = 2});
  ASSERT_TRUE(client.ok());
  auto health = (*client)->Health();
  ASSERT_FALSE(health.ok());
  EXPECT_EQ(health.status().code(), StatusCode::kUnavailable) << health.status().ToString();
  EXPECT_NE(health.status().message().find("cannot reach roomcatd"), std::string::npos);
}

}  // namespace
}  // namespace roomcat::server
