// The Prometheus endpoint: scraped over real HTTP, as Prometheus would.

#include <thread>

#include <gtest/gtest.h>

#include "client/roomcat_client.h"
#include "server/config.h"
#include "server/server.h"
#include "tests/server/metrics_scrape.h"
#include "tests/server/server_testing.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::server {
namespace {

using ::roomcat::servertest::Scrape;
using ::roomcat::servertest::Value;
using ::roomcat::testing::TempDir;

v1::ServerOptions MetricsOptions(const TempDir& dir, const std::string& metrics_address) {
  auto o = ParseServerOptions("listen_address: \"127.0.0.1:0\"\ncompute_threads: 1\n");
  EXPECT_TRUE(o.ok());
  o->set_database_path((dir / "roomcat.db").string());
  o->set_metrics_address(metrics_address);
  return *o;
}

TEST(MetricsTest, CallsAreCountedByMethodAndCodeAndGaugesAreSampled) {
  TempDir dir;
  auto server = RoomcatServer::Start(MetricsOptions(dir, "127.0.0.1:0"));
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  ASSERT_GT((*server)->metrics_port(), 0);
  client::RoomcatClient c((*server)->InProcessChannel(), {.deadline_s = 10});
  ASSERT_TRUE(c.ListDictionaries().ok());
  ASSERT_TRUE(c.ListDictionaries().ok());
  EXPECT_FALSE(c.ActivateDictionary("v9").ok());  // NOT_FOUND, counted as such

  const std::string text = Scrape((*server)->metrics_port());
  ASSERT_NE(text.find("200 OK"), std::string::npos) << text;
  EXPECT_EQ(Value(text, "roomcat_rpc_requests_total{code=\"OK\",method=\"/roomcat.v1."
                        "RoomCategorizer/ListDictionaries\"}"),
            2)
      << text;
  EXPECT_EQ(Value(text, "roomcat_rpc_requests_total{code=\"NOT_FOUND\",method=\"/roomcat.v1."
                        "RoomCategorizer/ActivateDictionary\"}"),
            1)
      << text;
  EXPECT_EQ(Value(text, "roomcat_rpc_duration_seconds_count{method=\"/roomcat.v1."
                        "RoomCategorizer/ListDictionaries\"}"),
            2)
      << text;
  EXPECT_EQ(Value(text, "roomcat_compute_threads"), 1) << text;
  EXPECT_EQ(Value(text, "roomcat_active_sessions"), 0) << text;
  EXPECT_EQ(Value(text, "roomcat_compute_queue_depth"), 0) << text;
  // No dictionary is active: no version series at all.
  EXPECT_EQ(text.find("roomcat_dictionary_info{"), std::string::npos) << text;
  // A server that follows no upstream has no follower series.
  EXPECT_EQ(text.find("roomcat_follower_"), std::string::npos) << text;
}

// Scrapes until `series` has a value (the status of a call that ended on
// the client's side is counted once the server's handler finishes it).
double AwaitValue(int port, const std::string& series) {
  for (int i = 0; i < 200; ++i) {
    const double v = Value(Scrape(port), series);
    if (v >= 0) return v;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return -1;
}

// A Session that keeps sending scans, without `end`, until the call is over.
void SendUntilTheCallEnds(RoomcatServer& server, grpc::ClientContext* ctx,
                          bool cancel_after_start) {
  auto stub = v1::RoomCategorizer::NewStub(server.InProcessChannel());
  auto stream = stub->Session(ctx);
  std::thread reader([&stream] {
    v1::SessionUpdate u;
    while (stream->Read(&u)) {
    }
  });
  const v1::RecordedSession recorded = servertest::LabelledSession("r1", "s1", "", 1);
  v1::SessionRequest start;
  *start.mutable_start() = recorded.start();
  ASSERT_TRUE(stream->Write(start));
  if (cancel_after_start) ctx->TryCancel();
  for (uint32_t i = 0; i < 100000; ++i) {
    v1::SessionRequest scan;
    *scan.mutable_scan() = recorded.scans(0);
    scan.mutable_scan()->mutable_header()->mutable_stamp()->set_sec(1 + i);
    if (!stream->Write(scan)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  reader.join();
  (void)stream->Finish();
}

TEST(MetricsTest, ExpiredAndCancelledCallsAreCountedAsSuch) {
  TempDir dir;
  auto server = RoomcatServer::Start(MetricsOptions(dir, "127.0.0.1:0"));
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  client::RoomcatClient c((*server)->InProcessChannel(), {.deadline_s = 30});
  auto info = c.ImportDictionary(servertest::DictionaryBytes(6), {});
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  ASSERT_TRUE(c.ActivateDictionary(info->version()).ok());
  const std::string session = "method=\"/roomcat.v1.RoomCategorizer/Session\"}";
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(1));
    SendUntilTheCallEnds(**server, &ctx, /*cancel_after_start=*/false);
  }
  const int port = (*server)->metrics_port();
  EXPECT_EQ(AwaitValue(port, "roomcat_rpc_requests_total{code=\"DEADLINE_EXCEEDED\"," + session),
            1);
  {
    grpc::ClientContext ctx;
    SendUntilTheCallEnds(**server, &ctx, /*cancel_after_start=*/true);
  }
  EXPECT_EQ(AwaitValue(port, "roomcat_rpc_requests_total{code=\"CANCELLED\"," + session), 1);
  const std::string text = Scrape(port);
  EXPECT_EQ(Value(text, "roomcat_rpc_requests_total{code=\"INVALID_ARGUMENT\"," + session), -1)
      << "neither call was refused as bad input\n"
      << text;
}

TEST(MetricsTest, ABusyMetricsPortIsRefusedNamingTheAddress) {
  TempDir dir;
  auto first = RoomcatServer::Start(MetricsOptions(dir, "127.0.0.1:0"));
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  TempDir other;
  const std::string taken = "127.0.0.1:" + std::to_string((*first)->metrics_port());
  auto second = RoomcatServer::Start(MetricsOptions(other, taken));
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kUnavailable);
  EXPECT_NE(second.status().message().find(taken), std::string::npos) << second.status().ToString();
}

TEST(MetricsTest, MetricsAreOffByDefault) {
  TempDir dir;
  auto server = RoomcatServer::Start(MetricsOptions(dir, ""));
  ASSERT_TRUE(server.ok());
  EXPECT_EQ((*server)->metrics_port(), 0);
}

}  // namespace
}  // namespace roomcat::server
