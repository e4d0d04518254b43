// ros_conversion.h with real roscpp messages (so built as C++17, as the
// node is: ros_wire.h).

#include "client/ros/ros_conversion.h"

#include <cmath>
#include <limits>

#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>

#include "client/ros/ros_wire.h"

namespace roomcat::ros_bridge {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

double StampOf(const v1::Header& h) { return h.stamp().sec() + 1e-9 * h.stamp().nanosec(); }

sensor_msgs::LaserScan Scan(std::vector<float> ranges) {
  sensor_msgs::LaserScan m;
  m.header.stamp = ros::Time(1700000000, 250000000);
  m.header.frame_id = "/laser";
  m.angle_increment = 0.01f;
  m.angle_min = -0.01f * (ranges.size() - 1) / 2;
  m.angle_max = -m.angle_min;
  m.range_min = 0.02f;
  m.range_max = 30.0f;
  m.ranges = std::move(ranges);
  return m;
}

TEST(RosConversionTest, NoReturnBeamsBecomePlusInfinityAsTheBagImporterMakesThem) {
  // 0 (the Neato driver), NaN, -inf, below range_min, above range_max; one return.
  auto scan = ScanFromRos1(Ros1Bytes(Scan({0.0f, kNaN, -kInf, 0.01f, 50.0f, 1.5f, kInf})), 5);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  ASSERT_EQ(scan->ranges_size(), 7);
  for (int i : {0, 1, 2, 3, 4, 6}) EXPECT_EQ(scan->ranges(i), kInf) << "beam " << i;
  EXPECT_FLOAT_EQ(scan->ranges(5), 1.5f);
}

TEST(RosConversionTest, TakesTheHeaderStampAndFrameNotTheReceiptTime) {
  auto scan = ScanFromRos1(Ros1Bytes(Scan({1.0f, 1.0f, 1.0f})), 99);
  ASSERT_TRUE(scan.ok());
  EXPECT_EQ(scan->header().stamp().sec(), 1700000000);
  EXPECT_EQ(scan->header().stamp().nanosec(), 250000000u);
  EXPECT_EQ(scan->header().frame_id(), "laser");
}

TEST(RosConversionTest, AZeroHeaderStampTakesTheReceiptTime) {
  sensor_msgs::LaserScan m = Scan({1.0f, 1.0f, 1.0f});
  m.header.stamp = ros::Time();
  auto scan = ScanFromRos1(Ros1Bytes(m), 42.5);
  ASSERT_TRUE(scan.ok());
  EXPECT_DOUBLE_EQ(StampOf(scan->header()), 42.5);
}

TEST(RosConversionTest, AScanWithOneBeamLessThanItsAnglesGetsTheAngleMaxOfItsRanges) {
  // 360 beams over [0, 2*pi] with a 2*pi/360 step: the angles imply 361.
  sensor_msgs::LaserScan m = Scan(std::vector<float>(360, 2.0f));
  m.angle_min = 0.0f;
  m.angle_increment = static_cast<float>(2 * M_PI / 360);
  m.angle_max = static_cast<float>(2 * M_PI);
  auto scan = ScanFromRos1(Ros1Bytes(m), 0);
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  EXPECT_NEAR(scan->angle_max(), 359 * m.angle_increment, 1e-5);
  EXPECT_EQ(std::lround((scan->angle_max() - scan->angle_min()) / scan->angle_increment()) + 1,
            360);
}

TEST(RosConversionTest, RefusesAnUnusableGeometry) {
  sensor_msgs::LaserScan m = Scan({1.0f, 1.0f, 1.0f});
  m.angle_increment = 0.0f;
  auto scan = ScanFromRos1(Ros1Bytes(m), 0);
  ASSERT_FALSE(scan.ok());
  EXPECT_EQ(scan.status().code(), StatusCode::kInvalidArgument);
}

TEST(RosConversionTest, OdometryKeepsXYAndTheYawOfTheQuaternion) {
  nav_msgs::Odometry m;
  m.header.stamp = ros::Time(10, 100000000);
  m.pose.pose.position.x = 1.5;
  m.pose.pose.position.y = -2.0;
  m.pose.pose.orientation.z = std::sin(0.6 / 2);
  m.pose.pose.orientation.w = std::cos(0.6 / 2);
  auto odom = OdometryFromRos1(Ros1Bytes(m), 99);
  ASSERT_TRUE(odom.ok()) << odom.status().ToString();
  EXPECT_EQ(odom->header().stamp().sec(), 10);
  EXPECT_EQ(odom->header().stamp().nanosec(), 100000000u);
  EXPECT_DOUBLE_EQ(odom->pose().x(), 1.5);
  EXPECT_DOUBLE_EQ(odom->pose().y(), -2.0);
  EXPECT_NEAR(odom->pose().yaw(), 0.6, 1e-12);
}

TEST(RosConversionTest, TfGivesTheOdomToBaseTransformsOnly) {
  tf2_msgs::TFMessage m;
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time(3, 0);
  t.header.frame_id = "/odom";
  t.child_frame_id = "base_link";
  t.transform.translation.x = 0.25;
  t.transform.rotation.w = 1.0;
  m.transforms.push_back(t);
  t.header.frame_id = "base_link";
  t.child_frame_id = "laser";  // the mount: not odometry
  m.transforms.push_back(t);
  auto odom = OdometryFromRos1Tf(Ros1Bytes(m), "odom", "base_link", 0);
  ASSERT_TRUE(odom.ok()) << odom.status().ToString();
  ASSERT_EQ(odom->size(), 1u);
  EXPECT_EQ((*odom)[0].header().stamp().sec(), 3);
  EXPECT_DOUBLE_EQ((*odom)[0].pose().x(), 0.25);
}

TEST(RosConversionTest, RawImageKeepsItsPixelsAndLayout) {
  sensor_msgs::Image m;
  m.header.stamp = ros::Time(7, 0);
  m.height = 2;
  m.width = 3;
  m.encoding = "rgb8";
  m.step = 9;
  m.data.assign(18, 200);
  auto image = ImageFromRos1(Ros1Bytes(m), 0);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  ASSERT_TRUE(image->has_raw());
  EXPECT_EQ(image->raw().width(), 3u);
  EXPECT_EQ(image->raw().height(), 2u);
  EXPECT_EQ(image->raw().step(), 9u);
  EXPECT_EQ(image->raw().encoding(), "rgb8");
  EXPECT_EQ(image->raw().data(), std::string(18, static_cast<char>(200)));
  EXPECT_EQ(image->header().stamp().sec(), 7);
}

TEST(RosConversionTest, CompressedImageFormatComesFromItsBytes) {
  sensor_msgs::CompressedImage m;
  m.header.stamp = ros::Time(8, 0);
  m.format = "rgb8; jpeg compressed bgr8";  // what image_transport writes; not trusted
  const std::string png = "\x89PNG\r\n\x1a\n rest";
  m.data.assign(png.begin(), png.end());
  auto image = CompressedImageFromRos1(Ros1Bytes(m), 0);
  ASSERT_TRUE(image.ok()) << image.status().ToString();
  ASSERT_TRUE(image->has_encoded());
  EXPECT_EQ(image->encoded().format(), "png");
  EXPECT_EQ(image->encoded().data(), png);
  m.data.assign(5, 'x');
  auto bad = CompressedImageFromRos1(Ros1Bytes(m), 0);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("neither JPEG nor PNG"), std::string::npos);
}

}  // namespace
}  // namespace roomcat::ros_bridge
