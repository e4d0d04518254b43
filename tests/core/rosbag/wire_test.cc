// The two serializations (ROS 1, CDR) and the messages a room is made of.

#include "core/rosbag/wire.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/rosbag/messages.h"
#include "tests/core/rosbag/bag_fixtures.h"

namespace roomcat::rosbag {
namespace {

std::string BigEndianU32(uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
          static_cast<char>(v)};
}
std::string BigEndianF32(float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  return BigEndianU32(v);
}

TEST(WireTest, CdrAlignsEachPrimitiveRelativeToThePayloadStart) {
  WireWriter w(Dialect::kCdr);
  w.U8(7);
  w.F64(2.5);
  w.String("ab");
  w.U32(9);
  // header 4 | u8 1 + pad 7 | f64 8 | len 4 + "ab\0" 3 + pad 1 | u32 4
  ASSERT_EQ(w.bytes().size(), 4u + 16u + 8u + 4u);
  EXPECT_EQ(w.bytes().substr(0, 4), std::string("\x00\x01\x00\x00", 4));
  auto r = WireReader::Open(w.bytes(), Dialect::kCdr);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  uint8_t a = 0;
  double b = 0;
  std::string s;
  uint32_t c = 0;
  ASSERT_TRUE(r->U8(&a).ok());
  ASSERT_TRUE(r->F64(&b).ok());
  ASSERT_TRUE(r->String(&s).ok());
  ASSERT_TRUE(r->U32(&c).ok());
  EXPECT_EQ(a, 7);
  EXPECT_EQ(b, 2.5);
  EXPECT_EQ(s, "ab");
  EXPECT_EQ(c, 9u);
}

TEST(WireTest, Ros1HasNoPaddingAndNoStringTerminator) {
  WireWriter w(Dialect::kRos1);
  w.U8(1);
  w.F64(1.0);
  w.String("ab");
  EXPECT_EQ(w.bytes().size(), 1u + 8u + 4u + 2u);
}

TEST(WireTest, BigEndianCdrLaserScanIsDecoded) {
  // A LaserScan as a big-endian CDR writer lays it out, by hand.
  std::string m("\x00\x00\x00\x00", 4);  // CDR_BE
  m += BigEndianU32(12) + BigEndianU32(500000000);  // stamp 12.5 s
  m += BigEndianU32(6) + std::string("laser\0", 6) + std::string(2, '\0');  // frame, pad to 4
  for (float f : {-1.0f, 1.0f, 1.0f, 0.0f, 0.1f, 0.1f, 4.0f}) m += BigEndianF32(f);
  m += BigEndianU32(3) + BigEndianF32(1.5f) + BigEndianF32(0.0f) + BigEndianF32(2.25f);
  m += BigEndianU32(0);
  auto s = DecodeLaserScan(m, Dialect::kCdr);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_DOUBLE_EQ(s->stamp, 12.5);
  EXPECT_EQ(s->frame_id, "laser");
  EXPECT_EQ(s->ranges, (std::vector<float>{1.5f, 0.0f, 2.25f}));
  EXPECT_EQ(s->angle_min, -1.0f);
  EXPECT_EQ(s->range_max, 4.0f);
  EXPECT_TRUE(s->intensities.empty());
}

TEST(WireTest, OtherEncapsulationsAreRefusedByName) {
  const std::string xcdr2("\x00\x07\x00\x00\x01\x00\x00\x00", 8);
  auto s = DecodeLaserScan(xcdr2, Dialect::kCdr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("not plain CDR"), std::string::npos) << s.status().message();
}

TEST(WireTest, ATruncatedMessageNamesTheByteOffset) {
  std::string m = EncodeLaserScan(testing::NeatoScan(1.0), Dialect::kCdr, "laser");
  m.resize(m.size() / 2);
  auto s = DecodeLaserScan(m, Dialect::kCdr);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("truncated message"), std::string::npos)
      << s.status().message();
  EXPECT_NE(s.status().message().find("at byte"), std::string::npos) << s.status().message();
}

class MessagesTest : public ::testing::TestWithParam<Dialect> {};

TEST_P(MessagesTest, LaserScanOdometryTfAndImagesSurviveEncodeDecode) {
  const Dialect d = GetParam();
  const sensor::LaserScan scan = testing::NeatoScan(1663967375.548411);
  auto s = DecodeLaserScan(EncodeLaserScan(scan, d, "base_laser_link"), d);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->ranges, scan.ranges);
  EXPECT_EQ(s->intensities, scan.intensities);
  EXPECT_EQ(s->angle_increment, scan.angle_increment);
  EXPECT_NEAR(s->stamp, scan.stamp, 1e-6);

  const sensor::Odometry odom{42.25, {1.5, -2.0, 3.0}, std::nullopt};
  std::string frame, child;
  auto o = DecodeOdometry(EncodeOdometry(odom, d, "odom", "base_link"), d, &frame, &child);
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->stamp, 42.25);
  EXPECT_NEAR(o->pose.x, 1.5, 1e-12);
  EXPECT_NEAR(o->pose.yaw, 3.0, 1e-12);
  EXPECT_EQ(frame, "odom");
  EXPECT_EQ(child, "base_link");

  auto tf = DecodeTf(EncodeTf({{5.0, "/odom", "base_link", {1, 2, -0.5}}}, d), d);
  ASSERT_TRUE(tf.ok()) << tf.status().ToString();
  ASSERT_EQ(tf->size(), 1u);
  EXPECT_EQ((*tf)[0].parent, "odom");  // the leading '/' of ROS 1 frames is dropped
  EXPECT_NEAR((*tf)[0].pose.yaw, -0.5, 1e-12);

  sensor::Image png;
  png.format = "png";
  png.data = testing::TinyPng();
  auto c = DecodeCompressedImage(EncodeCompressedImage(png, 3.0, d, "camera"), d);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->format, "png");
  EXPECT_EQ(c->data, png.data);

  sensor::Image raw;
  raw.width = 2;
  raw.height = 1;
  raw.encoding = "rgb8";
  raw.step = 6;
  raw.data = "abcdef";
  auto i = DecodeImage(EncodeImage(raw, 3.0, d, "camera"), d);
  ASSERT_TRUE(i.ok()) << i.status().ToString();
  EXPECT_EQ(i->encoding, "rgb8");
  EXPECT_EQ(i->data, "abcdef");
  EXPECT_EQ(i->step, 6);
}

TEST(MessagesTest, TypeNamesInBothSpellings) {
  EXPECT_EQ(KindOfType("sensor_msgs/msg/LaserScan"), MessageKind::kLaserScan);
  EXPECT_EQ(KindOfType("nav_msgs/Odometry"), MessageKind::kOdometry);
  EXPECT_EQ(KindOfType("sensor_msgs/PointCloud"), MessageKind::kOther);
  EXPECT_EQ(TypeName(MessageKind::kTf, Dialect::kCdr), "tf2_msgs/msg/TFMessage");
  EXPECT_EQ(TypeName(MessageKind::kTf, Dialect::kRos1), "tf2_msgs/TFMessage");
}

INSTANTIATE_TEST_SUITE_P(BothDialects, MessagesTest,
                         ::testing::Values(Dialect::kRos1, Dialect::kCdr));

}  // namespace
}  // namespace roomcat::rosbag
