#include "core/sensor/sensor_types.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace roomcat::sensor {
namespace {

LaserScan MakeScan(int n) {
  LaserScan s;
  s.angle_min = -1.0f;
  s.angle_increment = 0.00613592f;  // URG-04LX: 360° / 1024
  s.angle_max = s.angle_min + s.angle_increment * static_cast<float>(n - 1);
  s.range_min = 0.02f;
  s.range_max = 5.6f;
  s.ranges.assign(static_cast<size_t>(n), 1.0f);
  return s;
}

TEST(LaserScanTest, ValidScanPassesValidation) {
  const Status st = ValidateLaserScan(MakeScan(682));
  EXPECT_TRUE(st.ok()) << st.ToString();
}

TEST(LaserScanTest, ValidPointsSkipNoReturnBeams) {
  LaserScan s = MakeScan(6);
  s.ranges = {1.0f,
              std::numeric_limits<float>::quiet_NaN(),
              std::numeric_limits<float>::infinity(),
              0.01f /* below min */,
              6.0f /* above max */,
              5.6f /* exactly max: a return */};
  auto pts = ValidPoints(s);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0].beam, 0);
  EXPECT_EQ(pts[1].beam, 5);
  EXPECT_NEAR(pts[0].x, std::cos(-1.0), 1e-6);
  EXPECT_NEAR(pts[0].y, std::sin(-1.0), 1e-6);
}

TEST(LaserScanTest, RangesCountInconsistentWithAnglesIsRejected) {
  LaserScan s = MakeScan(100);
  s.ranges.pop_back();
  Status st = ValidateLaserScan(s);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("ranges has 99 entries"), std::string::npos)
      << st.message();
}

TEST(LaserScanTest, NonPositiveIncrementIsRejected) {
  LaserScan s = MakeScan(10);
  s.angle_increment = 0.0f;
  EXPECT_NE(ValidateLaserScan(s).message().find("angle_increment"),
            std::string::npos);
  s.angle_increment = -0.01f;
  EXPECT_FALSE(ValidateLaserScan(s).ok());
}

TEST(LaserScanTest, NanMetadataIsRejectedButNanRangesAreNot) {
  LaserScan s = MakeScan(10);
  s.ranges[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(ValidateLaserScan(s).ok());
  s.range_max = std::numeric_limits<float>::quiet_NaN();
  Status st = ValidateLaserScan(s);
  EXPECT_NE(st.message().find("range_max is not finite"), std::string::npos)
      << st.message();
}

TEST(LaserScanTest, BadRangeLimitsAndIntensitiesAreRejected) {
  LaserScan s = MakeScan(10);
  s.range_max = 0.01f;
  EXPECT_FALSE(ValidateLaserScan(s).ok());
  s = MakeScan(10);
  s.intensities = {1.0f, 2.0f};
  EXPECT_NE(ValidateLaserScan(s).message().find("intensities"),
            std::string::npos);
  s = MakeScan(10);
  s.ranges.clear();
  EXPECT_FALSE(ValidateLaserScan(s).ok());
}

TEST(ImageTest, RawImageSizeMustMatchStep) {
  Image im;
  im.width = 4;
  im.height = 2;
  im.encoding = "rgb8";
  im.step = 12;
  im.data.assign(24, '\0');
  EXPECT_TRUE(ValidateImage(im).ok());
  im.data.pop_back();
  EXPECT_FALSE(ValidateImage(im).ok());
  im.encoding = "yuv422";
  EXPECT_NE(ValidateImage(im).message().find("yuv422"), std::string::npos);
}

TEST(ImageTest, EncodedImageNeedsKnownFormatAndData) {
  Image im;
  im.format = "gif";
  // Not `im.data = "x"`: at -O3 GCC 12 inlines basic_string::_M_replace on a
  // string it cannot prove empty and warns -Wrestrict about a memcpy that
  // cannot happen (GCC bug 105329), which -Werror makes a Release build
  // failure. assign(count, char) takes no pointer, so there is nothing to
  // overlap.
  im.data.assign(1, 'x');
  EXPECT_FALSE(ValidateImage(im).ok());
  im.format = "jpeg";
  EXPECT_TRUE(ValidateImage(im).ok());
  im.data.clear();
  EXPECT_FALSE(ValidateImage(im).ok());
}

TEST(RoomSessionTest, ValidationNamesTheBadElement) {
  RoomSession s;
  s.scans.push_back(MakeScan(5));
  s.scans.push_back(MakeScan(5));
  s.scans[1].angle_increment = 0;
  Status st = ValidateRoomSession(s);
  EXPECT_EQ(st.message().rfind("scan 1: ", 0), 0u) << st.message();
}

TEST(PoseTest, BetweenInvertsCompose) {
  Pose2D a{1.0, 2.0, 0.5}, b{-0.3, 0.7, 2.9};
  Pose2D c = Compose(a, b);
  Pose2D d = Between(a, c);
  EXPECT_NEAR(d.x, b.x, 1e-12);
  EXPECT_NEAR(d.y, b.y, 1e-12);
  EXPECT_NEAR(d.yaw, b.yaw, 1e-12);
  EXPECT_NEAR(NormalizeAngle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
}

}  // namespace
}  // namespace roomcat::sensor
