// `roomcat load`: its guards (loopback only, bounds), its statistics and the
// generated rooms, and a run against an in-process roomcatd.

#include "client/load_command.h"

#include <gtest/gtest.h>

#include "core/sensor/sensor_proto.h"
#include "server/config.h"
#include "server/server.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::client {
namespace {

TEST(LoadCommandTest, AcceptsOnlyLoopbackAddresses) {
  for (const char* a : {"127.0.0.1:50051", "localhost:1", "127.8.9.10:5", "[::1]:50051",
                        "dns:///localhost:50051", "ipv4:127.0.0.1:9", "ipv6:[::1]:9",
                        "unix:/tmp/roomcat.sock"}) {
    EXPECT_TRUE(IsLoopbackAddress(a)) << a;
  }
  for (const char* a : {"10.0.0.1:50051", "roomcat:50051", "128.0.0.1:1", "127.0.0:1",
                        "0.0.0.0:50051", "[2001:db8::1]:1", "dns:///roomcat.fleet:50051",
                        "127.0.0.1.evil.com:1", "localhost.evil.com:1", ""}) {
    EXPECT_FALSE(IsLoopbackAddress(a)) << a;
  }
}

TEST(LoadCommandTest, RefusesUnboundedOrEmptyRuns) {
  EXPECT_TRUE(LoadOptions{}.Validate().ok());
  EXPECT_FALSE((LoadOptions{.sessions = 0}).Validate().ok());
  EXPECT_FALSE((LoadOptions{.concurrency = 0}).Validate().ok());
  EXPECT_FALSE((LoadOptions{.concurrency = kMaxLoadConcurrency + 1}).Validate().ok());
  EXPECT_FALSE((LoadOptions{.duration_s = 0}).Validate().ok());
  EXPECT_FALSE((LoadOptions{.duration_s = kMaxLoadDurationS + 1}).Validate().ok());
}

TEST(LoadCommandTest, QuantilesUseTheNearestRank) {
  const std::vector<double> v = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  EXPECT_EQ(Quantile(v, 0.5), 5);
  EXPECT_EQ(Quantile(v, 0.95), 10);
  EXPECT_EQ(Quantile(v, 0.0), 1);
  EXPECT_EQ(Quantile({}, 0.5), 0);
}

TEST(LoadCommandTest, GeneratedRoomsAreValidAndSeeded) {
  GeneratedRoomOptions o;
  o.scans = 30;
  const v1::RecordedSession a = GenerateLoadRoom(o, 3);
  ASSERT_EQ(a.scans_size(), 30);
  ASSERT_EQ(a.odometry_size(), 30);
  for (const auto& s : a.scans()) {
    auto scan = sensor::FromProto(s);
    ASSERT_TRUE(scan.ok()) << scan.status().ToString();
    EXPECT_TRUE(sensor::ValidateLaserScan(*scan).ok());
    int hits = 0;
    for (float r : scan->ranges) hits += std::isfinite(r) ? 1 : 0;
    EXPECT_GT(hits, o.beams / 2) << "a closed room returns most beams";
  }
  EXPECT_EQ(a.SerializeAsString(), GenerateLoadRoom(o, 3).SerializeAsString());
  EXPECT_NE(a.SerializeAsString(), GenerateLoadRoom(o, 4).SerializeAsString());
}

TEST(LoadCommandTest, CountsEverySessionAndItsErrorByStatus) {
  testing::TempDir dir;
  auto options = server::ParseServerOptions("listen_address: \"127.0.0.1:0\"\n");
  ASSERT_TRUE(options.ok());
  options->set_database_path((dir / "roomcat.db").string());
  auto srv = server::RoomcatServer::Start(*options);
  ASSERT_TRUE(srv.ok()) << srv.status().ToString();
  RoomcatClient client((*srv)->InProcessChannel(), {.deadline_s = 30});
  GeneratedRoomOptions room;
  room.scans = 5;
  // No dictionary is active: every session is refused at `start`, and the
  // report must say so instead of dropping them.
  const LoadReport r = RunLoad(client, {GenerateLoadRoom(room, 1), GenerateLoadRoom(room, 2)},
                               {.sessions = 7, .concurrency = 3, .duration_s = 60});
  EXPECT_EQ(r.started, 7);
  EXPECT_EQ(r.ok, 0);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors.begin()->first, StatusCode::kFailedPrecondition);
  EXPECT_EQ(r.errors.begin()->second, 7);
  EXPECT_NE(r.first_message.at(StatusCode::kFailedPrecondition).find("no dictionary is active"),
            std::string::npos);
  (*srv)->Shutdown();
  (*srv)->Wait();
}

}  // namespace
}  // namespace roomcat::client
