// ROS 2 bags (rosbag2 sqlite3: metadata.yaml + .db3, CDR) the tests write
// themselves: read, imported as a room, refused when damaged, and the round
// trip dataset room -> export -> import.

#include "storage/rosbag2.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/rosbag/messages.h"
#include "core/rosbag/room_import.h"
#include "core/sim/dataset.h"
#include "tests/core/rosbag/bag_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::storage {
namespace {

namespace fs = std::filesystem;
using roomcat::testing::TempDir;

fs::path WriteBag(const fs::path& dir, const rosbag::testing::Recording& r = {}) {
  auto w = Rosbag2Writer::Create(dir);
  EXPECT_TRUE(w.ok()) << w.status().ToString();
  EXPECT_TRUE(rosbag::testing::WriteRecording(**w, r).ok());
  EXPECT_TRUE((*w)->Close().ok());
  return dir;
}

TEST(Rosbag2Test, WrittenBagHasMetadataAndADb3AndReadsBack) {
  TempDir dir;
  const fs::path bag = WriteBag(dir / "tiny");
  EXPECT_TRUE(fs::exists(bag / "metadata.yaml"));
  EXPECT_TRUE(fs::exists(bag / "tiny_0.db3"));
  auto r = Rosbag2Reader::Open(bag);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::map<std::string, std::pair<std::string, int64_t>> topics;
  for (const auto& t : (*r)->topics()) topics[t.name] = {t.type, t.messages};
  EXPECT_EQ(topics["/scan"], std::make_pair(std::string("sensor_msgs/msg/LaserScan"), int64_t{30}));
  EXPECT_EQ(topics["/odom"].second, 62);
  // The .db3 alone reads the same.
  auto db3 = Rosbag2Reader::Open(bag / "tiny_0.db3");
  ASSERT_TRUE(db3.ok()) << db3.status().ToString();
  EXPECT_EQ((*db3)->topics().size(), (*r)->topics().size());
}

// A bag as rosbag2 writes it, built with SQLite directly (no roomcat writer):
// the tables of a Humble bag, one LaserScan in CDR, metadata.yaml beside.
TEST(Rosbag2Test, ABagBuiltWithSqliteAloneImports) {
  TempDir dir;
  fs::create_directory(dir / "hand");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "hand" / "hand_0.db3").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT "
                         "NOT NULL,serialization_format TEXT NOT NULL,offered_qos_profiles TEXT "
                         "NOT NULL);"
                         "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,"
                         "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
                         "INSERT INTO topics "
                         "VALUES(1,'/scan','sensor_msgs/msg/LaserScan','cdr','');",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sensor::LaserScan scan = rosbag::testing::NeatoScan(7.0);
  const std::string cdr = rosbag::EncodeLaserScan(scan, rosbag::Dialect::kCdr, "laser");
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id,timestamp,data) VALUES(1,?,?)",
                               -1, &st, nullptr),
            SQLITE_OK);
  for (int i = 0; i < 3; ++i) {
    sqlite3_bind_int64(st, 1, 7000000000 + i);
    sqlite3_bind_blob(st, 2, cdr.data(), static_cast<int>(cdr.size()), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(st), SQLITE_DONE);
    sqlite3_reset(st);
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  std::ofstream(dir / "hand" / "metadata.yaml")
      << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
         "  relative_file_paths:\n    - hand_0.db3\n  compression_format: \"\"\n";
  auto bag = Rosbag2Reader::Open(dir / "hand");
  ASSERT_TRUE(bag.ok()) << bag.status().ToString();
  auto room = rosbag::ImportRoom(**bag, "hand", "hand", {});
  ASSERT_TRUE(room.ok()) << room.status().ToString();
  EXPECT_EQ(room->scans.size(), 3u);
  EXPECT_EQ(room->scans[0].size(), 361);
  EXPECT_TRUE(room->recording.laser_only());
  EXPECT_EQ(room->recording.bag_format(), "rosbag2 sqlite3");
}

TEST(Rosbag2Test, AFullTurnScanWithOneBeamTooFewGetsTheAngleMaxItsRangesImply) {
  TempDir dir;
  auto w = Rosbag2Writer::Create(dir / "turn");
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE((*w)->AddTopic("/scan", "sensor_msgs/msg/LaserScan").ok());
  sensor::LaserScan s = rosbag::testing::NeatoScan(1.0);
  s.ranges.resize(360);  // 0 .. 2*pi in 1° steps, 360 ranges, as a 360-beam lidar writes it
  s.intensities.clear();
  ASSERT_TRUE((*w)->Write("/scan", 1, rosbag::EncodeLaserScan(s, rosbag::Dialect::kCdr, "l")).ok());
  ASSERT_TRUE((*w)->Close().ok());
  auto bag = Rosbag2Reader::Open(dir / "turn");
  ASSERT_TRUE(bag.ok());
  auto room = rosbag::ImportRoom(**bag, "turn", "turn", {});
  ASSERT_TRUE(room.ok()) << room.status().ToString();
  EXPECT_EQ(room->recording.angle_max_fixed_scans(), 1);
  EXPECT_EQ(room->recording.recorded_angle_max(), s.angle_max);
  EXPECT_EQ(sensor::ExpectedBeamCount(room->scans[0]), 360);
}

TEST(Rosbag2Test, ATruncatedDb3NamesTheByteWhereItEnds) {
  TempDir dir;
  rosbag::testing::Recording r;
  r.scans = 200;  // a few pages
  const fs::path bag = WriteBag(dir / "cut", r);
  const fs::path db3 = bag / "cut_0.db3";
  fs::resize_file(db3, fs::file_size(db3) / 2);
  auto opened = Rosbag2Reader::Open(bag);
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.status().code(), StatusCode::kDataLoss) << opened.status().ToString();
  EXPECT_NE(opened.status().message().find("truncated: the file ends at byte"), std::string::npos)
      << opened.status().message();
}

TEST(Rosbag2Test, CompressedBagsAndOtherSerializationsAreRefusedByName) {
  TempDir dir;
  const fs::path bag = WriteBag(dir / "z");
  std::ofstream(bag / "metadata.yaml", std::ios::app) << "  compression_format: zstd\n";
  auto r = Rosbag2Reader::Open(bag);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("zstd-compressed"), std::string::npos)
      << r.status().message();
}

TEST(Rosbag2Test, ExportThenImportGivesTheSameScansAndOdometryToStoredPrecision) {
  TempDir dir;
  // A stored room as import writes it (CARMEN: ranges to 0.1 mm, poses and
  // stamps to 1e-6), from a recording at real epoch stamps.
  rosbag::testing::Recording rec;
  rec.start = 1663967375.548411;
  const fs::path src = WriteBag(dir / "src", rec);
  auto bag = Rosbag2Reader::Open(src);
  ASSERT_TRUE(bag.ok());
  auto room = rosbag::ImportRoom(**bag, "src", "src", {});
  ASSERT_TRUE(room.ok()) << room.status().ToString();
  {
    auto w = rosbag::DatasetWriter::Begin(dir / "a");
    ASSERT_TRUE((*w)->AddRoom(*room).ok());
    ASSERT_TRUE((*w)->Commit().ok());
  }
  auto stored = sim::LoadRoom(dir / "a" / "rooms" / "src");
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();

  {
    auto w = Rosbag2Writer::Create(dir / "exported");
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(rosbag::ExportRoom(*stored, **w, {}).ok());
    ASSERT_TRUE((*w)->Close().ok());
  }
  auto exported = Rosbag2Reader::Open(dir / "exported");
  ASSERT_TRUE(exported.ok()) << exported.status().ToString();
  auto again = rosbag::ImportRoom(**exported, "src", "exported", {});
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  {
    auto w = rosbag::DatasetWriter::Begin(dir / "b");
    ASSERT_TRUE((*w)->AddRoom(*again).ok());
    ASSERT_TRUE((*w)->Commit().ok());
  }
  auto back = sim::LoadRoom(dir / "b" / "rooms" / "src");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  const auto& a = stored->session;
  const auto& b = back->session;
  ASSERT_EQ(a.scans.size(), b.scans.size());
  ASSERT_EQ(a.odometry.size(), b.odometry.size());
  for (size_t i = 0; i < a.scans.size(); ++i) {
    EXPECT_EQ(a.scans[i].ranges, b.scans[i].ranges) << "scan " << i;
    EXPECT_EQ(a.scans[i].angle_min, b.scans[i].angle_min);
    EXPECT_EQ(a.scans[i].angle_increment, b.scans[i].angle_increment);
    EXPECT_NEAR(a.scans[i].stamp, b.scans[i].stamp, 1e-6) << "scan " << i;
    EXPECT_NEAR(a.odometry[i].pose.x, b.odometry[i].pose.x, 1e-6);
    EXPECT_NEAR(a.odometry[i].pose.y, b.odometry[i].pose.y, 1e-6);
    EXPECT_NEAR(a.odometry[i].pose.yaw, b.odometry[i].pose.yaw, 1e-6);
  }
  EXPECT_EQ(b.images.size(), a.images.size());
  // The laser file holds the same text: every stored digit survived.
  std::ifstream fa(dir / "a" / "rooms" / "src" / "laser.clf.gz", std::ios::binary);
  std::ifstream fb(dir / "b" / "rooms" / "src" / "laser.clf.gz", std::ios::binary);
  std::stringstream sa, sb;
  sa << fa.rdbuf();
  sb << fb.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
}

}  // namespace
}  // namespace roomcat::storage
