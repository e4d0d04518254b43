// A bag as a dataset room (ROS 1 bags the tests write; the rosbag2 side is
// tests/storage/rosbag2_test.cc).

#include "core/rosbag/room_import.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "core/rosbag/messages.h"
#include "core/rosbag/ros1_bag.h"
#include "tests/core/rosbag/bag_fixtures.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::rosbag {
namespace {

namespace fs = std::filesystem;
using roomcat::testing::TempDir;

std::unique_ptr<Ros1BagReader> Bag(const fs::path& path, const testing::Recording& r) {
  auto w = Ros1BagWriter::Create(path);
  EXPECT_TRUE(w.ok());
  EXPECT_TRUE(testing::WriteRecording(**w, r).ok());
  EXPECT_TRUE((*w)->Close().ok());
  auto reader = Ros1BagReader::Open(path);
  EXPECT_TRUE(reader.ok()) << reader.status().ToString();
  return std::move(*reader);
}

std::vector<std::string> Entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  return out;
}

TEST(RoomImportTest, NeatoZerosBecomeNoReturnAndOdometryIsTakenAtEachScan) {
  TempDir dir;
  const testing::Recording rec;
  auto bag = Bag(dir / "neato.bag", rec);
  ImportOptions o;
  o.label = "kitchen";
  auto room = ImportRoom(*bag, "neato", "neato.bag", o);
  ASSERT_TRUE(room.ok()) << room.status().ToString();
  ASSERT_EQ(room->scans.size(), 30u);
  EXPECT_EQ(room->scans[0].size(), 361);
  EXPECT_TRUE(std::isinf(room->scans[0].ranges[0]));  // 0 as recorded
  EXPECT_TRUE(room->scans[0].IsReturn(1));
  EXPECT_EQ(room->recording.no_return_beams(), 30 * 52);
  EXPECT_EQ(room->recording.total_beams(), 30 * 361);
  EXPECT_EQ(room->recording.odometry_source(), "topic");
  EXPECT_FALSE(room->recording.laser_only());
  for (size_t i = 0; i < room->scans.size(); ++i) {
    const auto want = testing::RecordingPose(rec, room->scans[i].stamp);
    EXPECT_NEAR(room->odometry[i].pose.x, want.x, 1e-9);
    EXPECT_NEAR(room->odometry[i].pose.yaw, want.yaw, 1e-9);
  }
  EXPECT_EQ(room->metadata.category(), "kitchen");
  ASSERT_EQ(room->metadata.images_size(), 1);
  EXPECT_EQ(room->metadata.images(0), "000.png");

  auto w = DatasetWriter::Begin(dir / "out");
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE((*w)->AddRoom(*room).ok());
  ASSERT_TRUE((*w)->Commit().ok());
  auto ds = sim::LoadDataset(dir / "out");
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  auto loaded = sim::LoadRoom(ds->room_dirs.at(0));
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->session.scans.size(), 30u);
  EXPECT_TRUE(std::isinf(loaded->session.scans[0].ranges[0]));
  EXPECT_EQ(loaded->session.images.size(), 1u);
  EXPECT_TRUE(fs::exists(ds->room_dirs[0] / kRecordingFile));
  EXPECT_EQ(Entries(dir.path()).size(), 2u) << "neato.bag and out, no temporary folder";
}

TEST(RoomImportTest, OdometryFromTfWhenTheBagHasNoOdometryTopicComposedWithTheLaserMount) {
  TempDir dir;
  testing::Recording rec;
  rec.odometry = false;
  rec.tf = true;
  auto bag = Bag(dir / "tf.bag", rec);
  auto room = ImportRoom(*bag, "tf", "tf.bag", {});
  ASSERT_TRUE(room.ok()) << room.status().ToString();
  EXPECT_EQ(room->recording.odometry_source(), "tf");
  EXPECT_EQ(room->recording.odometry_topic(), "/tf odom->base_link");
  EXPECT_TRUE(room->recording.laser_mount_applied());
  EXPECT_EQ(room->recording.laser_frame(), "base_laser_link");
  EXPECT_NEAR(room->recording.laser_mount_yaw(), testing::kLaserMount.yaw, 1e-12);
  // Each pose is the laser's: the robot's odometry ⊕ the mount.
  for (size_t i = 0; i < room->scans.size(); ++i) {
    const auto want = sensor::Compose(testing::RecordingPose(rec, room->scans[i].stamp),
                                      testing::kLaserMount);
    EXPECT_NEAR(room->odometry[i].pose.x, want.x, 1e-9);
    EXPECT_NEAR(room->odometry[i].pose.y, want.y, 1e-9);
    EXPECT_NEAR(room->odometry[i].pose.yaw, want.yaw, 1e-9);
  }
}

TEST(RoomImportTest, ALaserOnlyBagImportsWithZeroPosesAndSaysSo) {
  TempDir dir;
  testing::Recording rec;
  rec.odometry = false;
  rec.image = false;
  auto bag = Bag(dir / "laser.bag", rec);
  auto room = ImportRoom(*bag, "laser", "laser.bag", {});
  ASSERT_TRUE(room.ok()) << room.status().ToString();
  EXPECT_TRUE(room->recording.laser_only());
  EXPECT_EQ(room->recording.odometry_source(), "none");
  for (const auto& o : room->odometry) EXPECT_EQ(o.pose, sensor::Pose2D{});
  EXPECT_EQ(room->metadata.category(), "");
  EXPECT_EQ(room->metadata.images_size(), 0);
}

TEST(RoomImportTest, ATimeRangeKeepsTheScansInside) {
  TempDir dir;
  auto bag = Bag(dir / "r.bag", {});
  ImportOptions o;
  o.from_s = 1.0;
  o.to_s = 2.0;
  auto room = ImportRoom(*bag, "r", "r.bag", o);
  ASSERT_TRUE(room.ok()) << room.status().ToString();
  EXPECT_EQ(room->scans.size(), 6u);  // 1.0, 1.2, ..., 2.0
  EXPECT_NEAR(room->recording.start_stamp() - 1000.0, 1.0, 1e-6);
}

TEST(RoomImportTest, MissingTopicsAndWrongTypesAreNamed) {
  TempDir dir;
  auto bag = Bag(dir / "b.bag", {});
  ImportOptions o;
  o.scan_topic = "/base_scan";
  auto r = ImportRoom(*bag, "b", "b.bag", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no scan topic /base_scan"), std::string::npos)
      << r.status().message();
  EXPECT_NE(r.status().message().find("/scan (sensor_msgs/LaserScan)"), std::string::npos)
      << "the error lists the topics the bag has: " << r.status().message();

  o.scan_topic = "/odom";
  r = ImportRoom(*bag, "b", "b.bag", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("topic /odom has type nav_msgs/Odometry, expected "
                                      "sensor_msgs/LaserScan"),
            std::string::npos)
      << r.status().message();

  o = {};
  o.odom_topic = "/wheel_odom";
  o.odom_topic_given = true;
  r = ImportRoom(*bag, "b", "b.bag", o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("no odometry topic /wheel_odom"), std::string::npos);

  o = {};
  o.label = "garage";
  EXPECT_FALSE(ImportRoom(*bag, "b", "b.bag", o).ok());
}

TEST(RoomImportTest, AMessageThatDoesNotDecodeNamesTopicIndexAndByte) {
  TempDir dir;
  auto w = Ros1BagWriter::Create(dir / "bad.bag");
  ASSERT_TRUE(w.ok());
  ASSERT_TRUE((*w)->AddTopic("/scan", "sensor_msgs/LaserScan").ok());
  ASSERT_TRUE((*w)->Write("/scan", 1, std::string(10, '\x01')).ok());
  ASSERT_TRUE((*w)->Close().ok());
  auto bag = Ros1BagReader::Open(dir / "bad.bag");
  ASSERT_TRUE(bag.ok());
  auto r = ImportRoom(**bag, "bad", "bad.bag", {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("topic /scan message 0: truncated message"),
            std::string::npos)
      << r.status().message();
  EXPECT_NE(r.status().message().find("at byte"), std::string::npos) << r.status().message();
}

TEST(RoomImportTest, AFailedImportLeavesNothingInTheOutputFolder) {
  TempDir dir;
  {
    auto w = DatasetWriter::Begin(dir / "out");
    ASSERT_TRUE(w.ok());
    auto bag = Bag(dir / "b.bag", {});
    auto room = ImportRoom(*bag, "b", "b.bag", {});
    ASSERT_TRUE(room.ok());
    ASSERT_TRUE((*w)->AddRoom(*room).ok());
    // A second room of the same name fails; the writer is dropped uncommitted.
    EXPECT_FALSE((*w)->AddRoom(*room).ok());
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  EXPECT_EQ(Entries(dir.path()), std::vector<std::string>{"b.bag"});
  fs::create_directory(dir / "full");
  std::ofstream(dir / "full" / "x") << "x";
  EXPECT_EQ(DatasetWriter::Begin(dir / "full").status().code(), StatusCode::kAlreadyExists);
}

TEST(RoomImportTest, Ros1ExportThenImportGivesTheSameScansAndOdometry) {
  TempDir dir;
  auto bag = Bag(dir / "src.bag", {});
  auto room = ImportRoom(*bag, "src", "src.bag", {});
  ASSERT_TRUE(room.ok());
  {
    auto w = DatasetWriter::Begin(dir / "a");
    ASSERT_TRUE((*w)->AddRoom(*room).ok());
    ASSERT_TRUE((*w)->Commit().ok());
  }
  auto stored = sim::LoadRoom(dir / "a" / "rooms" / "src");
  ASSERT_TRUE(stored.ok()) << stored.status().ToString();
  {
    auto w = Ros1BagWriter::Create(dir / "again.bag");
    ASSERT_TRUE(ExportRoom(*stored, **w, {}).ok());
    ASSERT_TRUE((*w)->Close().ok());
  }
  auto again_bag = Ros1BagReader::Open(dir / "again.bag");
  ASSERT_TRUE(again_bag.ok()) << again_bag.status().ToString();
  auto again = ImportRoom(**again_bag, "src", "again.bag", {});
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  ASSERT_EQ(again->scans.size(), stored->session.scans.size());
  for (size_t i = 0; i < again->scans.size(); ++i) {
    EXPECT_EQ(again->scans[i].ranges, stored->session.scans[i].ranges) << i;
    EXPECT_NEAR(again->scans[i].stamp, stored->session.scans[i].stamp, 1e-6);
    EXPECT_NEAR(again->odometry[i].pose.x, stored->session.odometry[i].pose.x, 1e-9);
    EXPECT_NEAR(again->odometry[i].pose.yaw, stored->session.odometry[i].pose.yaw, 1e-9);
  }
  EXPECT_EQ(again->image_bytes.size(), 1u);
}

}  // namespace
}  // namespace roomcat::rosbag

namespace roomcat::rosbag {
namespace {

TEST(RoomImportTest, RawImagesAreStoredAsPngWithTheirPixels) {
  TempDir dir;
  testing::Recording rec;
  rec.image = false;
  auto w = Ros1BagWriter::Create(dir / "raw.bag");
  ASSERT_TRUE(testing::WriteRecording(**w, rec).ok());
  ASSERT_TRUE((*w)->AddTopic("/camera/image_raw", "sensor_msgs/Image").ok());
  sensor::Image raw;
  raw.width = 4;
  raw.height = 2;
  raw.encoding = "rgb8";
  raw.step = 12;
  for (int i = 0; i < 8; ++i) raw.data += std::string{char(200), char(i * 10), char(5)};
  for (int i = 0; i < 3; ++i) {
    const double t = rec.start + i;
    ASSERT_TRUE((*w)->Write("/camera/image_raw", StampToNanos(t),
                            EncodeImage(raw, t, Dialect::kRos1, "camera"))
                    .ok());
  }
  ASSERT_TRUE((*w)->Close().ok());
  auto bag = Ros1BagReader::Open(dir / "raw.bag");
  ASSERT_TRUE(bag.ok());
  ImportOptions o;
  o.max_images = 2;  // of 3
  auto room = ImportRoom(**bag, "raw", "raw.bag", o);
  ASSERT_TRUE(room.ok()) << room.status().ToString();
  EXPECT_EQ(room->recording.image_topic(), "/camera/image_raw");
  EXPECT_EQ(room->recording.image_messages(), 3);
  ASSERT_EQ(room->metadata.images_size(), 2);
  EXPECT_EQ(room->metadata.images(1), "001.png");
  const std::string& png = room->image_bytes[0];
  const cv::Mat m = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
  ASSERT_EQ(m.cols, 4);
  ASSERT_EQ(m.rows, 2);
  const auto px = m.at<cv::Vec3b>(0, 3);  // BGR of rgb (200, 30, 5)
  EXPECT_EQ(px[2], 200);
  EXPECT_EQ(px[1], 30);
  EXPECT_EQ(px[0], 5);
}

}  // namespace
}  // namespace roomcat::rosbag
