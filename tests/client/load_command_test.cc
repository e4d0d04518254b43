// `roomcat load`: its guards (loopback only, bounds), its statistics and the
// generated rooms, the real-time pacing schedule (as data, no clock), and
// runs against an in-process roomcatd.

#include "client/load_command.h"

#include <unistd.h>

#include <map>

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


// 30 scans at 10 Hz (stamps 0.0 .. 2.9 s) and `images` encoded images of
// 100 bytes each.
v1::RecordedSession PacedRoom(int images) {
  GeneratedRoomOptions o;
  o.scans = 30;
  v1::RecordedSession room = GenerateLoadRoom(o, 1);
  for (int i = 0; i < images; ++i) {
    room.add_images()->mutable_encoded()->set_data(std::string(100, static_cast<char>('a' + i)));
  }
  return room;
}

double StampOf(const v1::Header& h) { return h.stamp().sec() + 1e-9 * h.stamp().nanosec(); }

TEST(LoadCommandTest, RealtimeScheduleSendsSensorsAtTheirStampsAndImagesAtTheRate) {
  const v1::RecordedSession room = PacedRoom(3);
  // Images at 0, 1.05 and 2.1 s, inside the 2.9 s visit; 40-byte chunks make
  // three chunks per image.
  const SessionSchedule s = RealtimeSchedule(room, 1.05, 40);
  ASSERT_EQ(s.messages.size(), s.due_s.size());
  ASSERT_EQ(s.messages.size(), 1u + 30 + 30 + 3 * 3 + 1);
  EXPECT_TRUE(s.messages.front().has_start());
  EXPECT_EQ(s.due_s.front(), 0.0);
  EXPECT_TRUE(s.messages.back().has_end());
  EXPECT_NEAR(s.due_s.back(), 2.9, 1e-9) << "end goes with the last scan";
  int scans = 0, odometry = 0;
  std::map<std::string, std::vector<double>> image_due;
  for (std::size_t i = 0; i < s.messages.size(); ++i) {
    if (i > 0) {
      EXPECT_GE(s.due_s[i], s.due_s[i - 1]) << "due times never go back, message " << i;
    }
    const v1::SessionRequest& m = s.messages[i];
    if (m.has_scan()) {
      EXPECT_NEAR(s.due_s[i], StampOf(m.scan().header()), 1e-9);
      ++scans;
    } else if (m.has_odometry()) {
      EXPECT_NEAR(s.due_s[i], StampOf(m.odometry().header()), 1e-9);
      ++odometry;
    } else if (m.has_image_chunk()) {
      image_due[m.image_chunk().image_id()].push_back(s.due_s[i]);
    }
  }
  EXPECT_EQ(scans, 30);
  EXPECT_EQ(odometry, 30);
  ASSERT_EQ(image_due.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const auto& due = image_due.at("img" + std::to_string(k));
    ASSERT_EQ(due.size(), 3u) << "every chunk of image " << k;
    for (double d : due) EXPECT_NEAR(d, k * 1.05, 1e-9) << "image " << k;
  }
  // The same messages as a burst, only reordered: as many of each kind.
  const SessionSchedule burst = BurstSchedule(room, 40);
  EXPECT_EQ(burst.messages.size(), s.messages.size());
  for (double d : burst.due_s) EXPECT_EQ(d, 0.0);
}

TEST(LoadCommandTest, RealtimeScheduleStaysUntilTheLastImage) {
  // Three images every 2 s end at 4 s, after the last scan (2.9 s): `end`
  // follows the last image, and the scans keep their stamps.
  const SessionSchedule s = RealtimeSchedule(PacedRoom(3), 2.0);
  ASSERT_TRUE(s.messages.back().has_end());
  EXPECT_NEAR(s.due_s.back(), 4.0, 1e-9);
  ASSERT_TRUE(s.messages[s.messages.size() - 2].has_image_chunk());
  EXPECT_EQ(s.messages[s.messages.size() - 2].image_chunk().image_id(), "img2");
  double last_scan = -1;
  for (std::size_t i = 0; i < s.messages.size(); ++i) {
    if (s.messages[i].has_scan()) last_scan = s.due_s[i];
  }
  EXPECT_NEAR(last_scan, 2.9, 1e-9);
  // A laser-only room ends with its last scan.
  EXPECT_NEAR(RealtimeSchedule(PacedRoom(0), 3.0).due_s.back(), 2.9, 1e-9);
}

TEST(LoadCommandTest, ParsesConcurrencySweeps) {
  std::vector<int> steps;
  ASSERT_TRUE(ParseConcurrencyList("1,2,4,8", &steps));
  EXPECT_EQ(steps, (std::vector<int>{1, 2, 4, 8}));
  ASSERT_TRUE(ParseConcurrencyList("3", &steps));
  EXPECT_EQ(steps, (std::vector<int>{3}));
  EXPECT_FALSE(ParseConcurrencyList("", &steps));
  EXPECT_FALSE(ParseConcurrencyList("1,,2", &steps));
  EXPECT_FALSE(ParseConcurrencyList("1,x", &steps));
}

TEST(LoadCommandTest, ReadsItsOwnCpuTime) {
  EXPECT_GE(ProcessCpuSeconds(static_cast<int>(getpid())), 0.0);
  EXPECT_LT(ProcessCpuSeconds(0), 0.0) << "no /proc/0/stat";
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
  // Paced the same: refused sessions count as misses of the 2 s bound.
  const LoadReport paced = RunLoad(client, {GenerateLoadRoom(room, 1)},
                                   {.sessions = 2, .concurrency = 2, .duration_s = 60,
                                    .pace = LoadPace::kRealtime});
  EXPECT_EQ(paced.started, 2);
  EXPECT_EQ(paced.ok, 0);
  EXPECT_EQ(paced.within_target, 0);
  EXPECT_EQ(paced.errors.at(StatusCode::kFailedPrecondition), 2);
  (*srv)->Shutdown();
  (*srv)->Wait();
}

}  // namespace
}  // namespace roomcat::client
