#include "server/server.h"

#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>

#include "client/roomcat_client.h"
#include "server/config.h"
#include "storage/schema.h"
#include "storage/training_store.h"
#include "tests/server/server_testing.h"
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
  v1::CategorizeRequest request;
  request.mutable_session()->mutable_start()->set_robot_id("r1");
  const grpc::Status s = stub->Categorize(&ctx, request, &response);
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

TEST(ServerTest, ASecondServerOnTheSameStoreIsRefusedNamingTheFirst) {
  TempDir dir, other;
  auto first = RoomcatServer::Start(TestOptions(dir));
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  auto o = TestOptions(dir);  // a different port, the same database
  auto second = RoomcatServer::Start(o);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kFailedPrecondition)
      << second.status().ToString();
  EXPECT_NE(second.status().message().find("pid " + std::to_string(getpid())), std::string::npos)
      << second.status().ToString();
  EXPECT_EQ(StartFailureExitCode(second.status()), 2);
  // The first still serves; once it is gone the store can be opened again.
  client::RoomcatClient client((*first)->InProcessChannel(), {.deadline_s = 5});
  EXPECT_TRUE(client.Health().ok());
  first->reset();
  EXPECT_TRUE(RoomcatServer::Start(TestOptions(dir)).ok());
}

TEST(ServerTest, AnActiveDictionaryWhoseBytesFailTheirSha256ExitsTwo) {
  TempDir dir;
  {
    auto server = RoomcatServer::Start(TestOptions(dir));
    ASSERT_TRUE(server.ok());
    client::RoomcatClient client((*server)->InProcessChannel(), {.deadline_s = 30});
    auto info = client.ImportDictionary(servertest::DictionaryBytes(6), {});
    ASSERT_TRUE(info.ok()) << info.status().ToString();
    ASSERT_TRUE(client.ActivateDictionary(info->version()).ok());
  }
  {
    auto db = storage::OpenRoomcatDatabase(dir / "roomcat.db");
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE((*db)->Execute("DROP TRIGGER dictionaries_immutable").ok());
    ASSERT_TRUE((*db)->Execute("UPDATE dictionaries SET content = "
                               "CAST(substr(content, 1, length(content) - 1) || 'x' AS BLOB)")
                    .ok());
  }
  auto server = RoomcatServer::Start(TestOptions(dir));
  ASSERT_FALSE(server.ok());
  EXPECT_EQ(server.status().code(), StatusCode::kDataLoss) << server.status().ToString();
  EXPECT_NE(server.status().message().find("sha256"), std::string::npos)
      << server.status().ToString();
  EXPECT_EQ(StartFailureExitCode(server.status()), 2) << "a restart cannot fix it";
}

TEST(ServerTest, AFileThatIsNotADatabaseExitsTwo) {
  TempDir dir;
  std::ofstream(dir / "roomcat.db") << std::string(10000, 'z');
  auto server = RoomcatServer::Start(TestOptions(dir));
  ASSERT_FALSE(server.ok());
  EXPECT_NE(server.status().message().find("not a database"), std::string::npos)
      << server.status().ToString();
  EXPECT_EQ(StartFailureExitCode(server.status()), 2);
}

TEST(ServerTest, GarbageOverAMiddlePageExitsTwo) {
  TempDir dir;
  {
    auto server = RoomcatServer::Start(TestOptions(dir));
    ASSERT_TRUE(server.ok());
    client::RoomcatClient client((*server)->InProcessChannel(), {.deadline_s = 30});
    for (int salt = 0; salt < 4; ++salt) {
      ASSERT_TRUE(client.ImportDictionary(servertest::DictionaryBytes(30, salt), {}).ok());
    }
  }
  {
    auto db = storage::OpenRoomcatDatabase(dir / "roomcat.db");
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE((*db)->Execute("PRAGMA wal_checkpoint(TRUNCATE)").ok());
  }
  const auto size = std::filesystem::file_size(dir / "roomcat.db");
  ASSERT_GT(size, 8u * 4096);
  {
    std::fstream f(dir / "roomcat.db", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>((size / 4096 / 2) * 4096));
    const std::string garbage(4096, '\x5a');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  auto server = RoomcatServer::Start(TestOptions(dir));
  ASSERT_FALSE(server.ok()) << "a corrupt store must not serve";
  EXPECT_EQ(server.status().code(), StatusCode::kDataLoss) << server.status().ToString();
  EXPECT_EQ(StartFailureExitCode(server.status()), 2);
}

TEST(ServerTest, SessionIdsAreUniquePerRobot) {
  TempDir dir;
  auto server = RoomcatServer::Start(TestOptions(dir));
  ASSERT_TRUE(server.ok());
  client::RoomcatClient client((*server)->InProcessChannel(), {.deadline_s = 30});
  ASSERT_TRUE(client.UploadSession(servertest::LabelledSession("robot-a", "sec-4", "kitchen")).ok());
  auto b = client.UploadSession(servertest::LabelledSession("robot-b", "sec-4", "kitchen"));
  EXPECT_TRUE(b.ok()) << "robot B's sec-4 is not robot A's: " << b.status().ToString();
  auto again = client.UploadSession(servertest::LabelledSession("robot-a", "sec-4", "bedroom"));
  EXPECT_EQ(again.status().code(), StatusCode::kAlreadyExists) << again.status().ToString();
  (*server)->Shutdown();
  (*server)->Wait();
  auto db = storage::OpenRoomcatDatabase(dir / "roomcat.db");
  ASSERT_TRUE(db.ok());
  auto sessions = storage::NewSqliteTrainingStore(db->get())->ListSessions();
  ASSERT_TRUE(sessions.ok());
  ASSERT_EQ(sessions->size(), 2u);
  EXPECT_EQ((*sessions)[0].category(), "kitchen") << "the refused upload changed nothing";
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
  EXPECT_EQ(StartFailureExitCode(DataLossError("store is corrupt")), 2);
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
