// Dictionary versions through the service: import, export, activate, watch,
// and what survives a restart.

#include <atomic>
#include <future>
#include <thread>

#include <gtest/gtest.h>

#include "client/roomcat_client.h"
#include "core/vision/feature_extractor.h"
#include "server/config.h"
#include "server/server.h"
#include "storage/dictionary_store.h"
#include "storage/sha256.h"
#include "tests/server/server_testing.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

using ::grpc::health::v1::HealthCheckResponse;
using ::roomcat::servertest::DictionaryBytes;
using ::roomcat::testing::TempDir;

v1::ServerOptions TestOptions(const TempDir& dir) {
  auto o = ParseServerOptions("listen_address: \"127.0.0.1:0\"\ncompute_threads: 1\n");
  EXPECT_TRUE(o.ok());
  o->set_database_path((dir / "roomcat.db").string());
  return *o;
}

struct Fixture {
  explicit Fixture(const TempDir& dir) : server(std::move(*RoomcatServer::Start(TestOptions(dir)))),
        client(server->InProcessChannel(), {.deadline_s = 10}) {}
  std::unique_ptr<RoomcatServer> server;
  client::RoomcatClient client;
};

TEST(DictionaryRpcTest, ImportInChunksThenExportGivesTheSameBytes) {
  TempDir dir;
  Fixture f(dir);
  const std::string bytes = DictionaryBytes(40);
  auto imported = f.client.ImportDictionary(bytes, {}, /*chunk_bytes=*/1000);
  ASSERT_TRUE(imported.ok()) << imported.status().ToString();
  EXPECT_EQ(imported->version(), "v1");
  EXPECT_EQ(imported->origin(), "import");
  EXPECT_EQ(imported->content_sha256(), storage::Sha256Hex(bytes));
  auto exported = f.client.ExportDictionary("v1", /*chunk_bytes=*/777);
  ASSERT_TRUE(exported.ok()) << exported.status().ToString();
  EXPECT_EQ(exported->second, bytes);
  auto list = f.client.ListDictionaries();
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->dictionaries_size(), 1);
  EXPECT_EQ(list->dictionaries(0).vision_exemplars_per_category(0), 14);
  EXPECT_EQ(list->dictionaries(0).laser_exemplars_per_category(0), 0);
  EXPECT_EQ(list->active_version(), "");
}

TEST(DictionaryRpcTest, AHashMismatchStoresNothing) {
  TempDir dir;
  Fixture f(dir);
  v1::DictionaryInfo announced;
  announced.set_content_sha256(storage::Sha256Hex("something else"));
  auto r = f.client.ImportDictionary(DictionaryBytes(5), announced, 100);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kDataLoss) << r.status().ToString();
  EXPECT_EQ(f.client.ListDictionaries()->dictionaries_size(), 0);
}

TEST(DictionaryRpcTest, MalformedImportStreamsAreRefused) {
  TempDir dir;
  Fixture f(dir);
  auto stub = v1::RoomCategorizer::NewStub(f.server->InProcessChannel());
  auto send = [&](const std::vector<v1::DictionaryChunk>& chunks) {
    grpc::ClientContext ctx;
    v1::DictionaryInfo response;
    auto writer = stub->ImportDictionary(&ctx, &response);
    for (const auto& c : chunks) {
      if (!writer->Write(c)) break;
    }
    writer->WritesDone();
    return writer->Finish();
  };
  const std::string bytes = DictionaryBytes(3);
  v1::DictionaryChunk first;
  first.mutable_info()->set_content_sha256(storage::Sha256Hex(bytes));
  first.set_data(bytes.substr(0, 10));

  // No info on the first chunk.
  v1::DictionaryChunk bare;
  bare.set_data(bytes);
  bare.set_last(true);
  auto s = send({bare});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("content_sha256"), std::string::npos) << s.error_message();

  // A gap in the offsets.
  v1::DictionaryChunk gap;
  gap.set_offset(20);
  gap.set_data(bytes.substr(20));
  gap.set_last(true);
  s = send({first, gap});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("offset 20, expected 10"), std::string::npos)
      << s.error_message();
  EXPECT_NE(s.error_message().find("nothing was stored"), std::string::npos)
      << s.error_message();

  // Cut off before the last chunk.
  s = send({first});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("nothing was stored"), std::string::npos);

  // Not a dictionary at all (hash right, content garbage).
  const std::string garbage = "\x08\x96\x01 nonsense \xff";
  v1::DictionaryChunk g;
  g.mutable_info()->set_content_sha256(storage::Sha256Hex(garbage));
  g.set_data(garbage);
  g.set_last(true);
  s = send({g});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();

  EXPECT_EQ(f.client.ListDictionaries()->dictionaries_size(), 0);
}

TEST(DictionaryRpcTest, ActivationMakesTheCategorizerReady) {
  TempDir dir;
  Fixture f(dir);
  EXPECT_EQ(f.client.Health()->categorizer, HealthCheckResponse::NOT_SERVING);
  auto missing = f.client.ActivateDictionary("v3");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  ASSERT_TRUE(f.client.ImportDictionary(DictionaryBytes(6), {}).ok());
  auto active = f.client.ActivateDictionary("v1");
  ASSERT_TRUE(active.ok()) << active.status().ToString();
  EXPECT_TRUE(active->active());
  auto health = f.client.Health();
  EXPECT_EQ(health->categorizer, HealthCheckResponse::SERVING);
  EXPECT_EQ(health->info.active_dictionary(), "v1");
  EXPECT_EQ(f.client.GetDictionary("")->version(), "v1");
}

TEST(DictionaryRpcTest, WatchersSeeNewAndActivatedVersions) {
  TempDir dir;
  Fixture f(dir);
  ASSERT_TRUE(f.client.ImportDictionary(DictionaryBytes(3), {}).ok());
  ASSERT_TRUE(f.client.ActivateDictionary("v1").ok());

  std::vector<v1::DictionaryEvent> events;
  std::mutex mutex;
  std::condition_variable cv;
  std::thread watcher([&] {
    const Status s = f.client.WatchDictionaries(true, [&](const v1::DictionaryEvent& e) {
      std::lock_guard<std::mutex> lock(mutex);
      events.push_back(e);
      cv.notify_all();
      return events.size() < 3;
    });
    EXPECT_TRUE(s.ok()) << s.ToString();
  });
  {
    std::unique_lock<std::mutex> lock(mutex);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(10), [&] { return events.size() >= 1; }));
  }
  ASSERT_TRUE(f.client.ImportDictionary(DictionaryBytes(4), {}).ok());
  ASSERT_TRUE(f.client.ActivateDictionary("v2").ok());
  watcher.join();
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].kind(), v1::DictionaryEvent::CURRENT);
  EXPECT_EQ(events[0].info().version(), "v1");
  EXPECT_EQ(events[1].kind(), v1::DictionaryEvent::CREATED);
  EXPECT_EQ(events[1].info().version(), "v2");
  EXPECT_EQ(events[2].kind(), v1::DictionaryEvent::ACTIVATED);
  EXPECT_EQ(events[2].info().version(), "v2");
}

TEST(DictionaryRpcTest, ShutdownEndsOpenWatchStreams) {
  TempDir dir;
  Fixture f(dir);
  ASSERT_TRUE(f.client.ImportDictionary(DictionaryBytes(3), {}).ok());
  ASSERT_TRUE(f.client.ActivateDictionary("v1").ok());
  std::promise<void> established;
  std::thread watcher([&] {
    bool first = true;
    const Status s = f.client.WatchDictionaries(true, [&](const v1::DictionaryEvent&) {
      if (first) established.set_value();
      first = false;
      return true;  // never stops by itself
    });
    // UNAVAILABLE either way: the server's "shutting down" status, or, when
    // the in-process transport closes before that status is delivered,
    // "transport closed". What matters is that the stream ends.
    EXPECT_EQ(s.code(), StatusCode::kUnavailable) << s.ToString();
  });
  established.get_future().wait();
  f.server->Shutdown();  // must not wait out the grace period for the watch
  watcher.join();
}

TEST(DictionaryRpcTest, VersionsAndActivationSurviveARestart) {
  TempDir dir;
  {
    Fixture f(dir);
    ASSERT_TRUE(f.client.ImportDictionary(DictionaryBytes(3), {}).ok());
    ASSERT_TRUE(f.client.ImportDictionary(DictionaryBytes(5), {}).ok());
    ASSERT_TRUE(f.client.ActivateDictionary("v2").ok());
  }
  Fixture f(dir);
  auto health = f.client.Health();
  ASSERT_TRUE(health.ok());
  EXPECT_EQ(health->categorizer, HealthCheckResponse::SERVING) << "ready again after restart";
  EXPECT_EQ(health->info.active_dictionary(), "v2");
  auto list = f.client.ListDictionaries();
  ASSERT_EQ(list->dictionaries_size(), 2);
  EXPECT_EQ(f.client.ExportDictionary("v1")->second, DictionaryBytes(3));
}

TEST(DictionaryRpcTest, ExportOfAnUnknownVersionIsNotFound) {
  TempDir dir;
  Fixture f(dir);
  auto r = f.client.ExportDictionary("v42");
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find("v42"), std::string::npos);
  EXPECT_EQ(f.client.ExportDictionary("").status().code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace roomcat::server
