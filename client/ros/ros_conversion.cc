#include "client/ros/ros_conversion.h"

#include <cstdlib>
#include <limits>

#include "core/rosbag/messages.h"
#include "core/sensor/sensor_proto.h"

namespace roomcat::ros_bridge {
namespace {

using rosbag::Dialect;

double StampOr(double header_stamp, double received_s) {
  return header_stamp > 0 ? header_stamp : received_s;
}

Result<v1::Image> Checked(sensor::Image image, double received_s) {
  image.stamp = StampOr(image.stamp.value_or(0.0), received_s);
  RC_RETURN_IF_ERROR(sensor::ValidateImage(image));
  return sensor::ToProto(image);
}

}  // namespace

Result<v1::LaserScan> ScanFromRos1(std::string_view bytes, double received_s) {
  RC_ASSIGN_OR_RETURN(sensor::LaserScan scan, rosbag::DecodeLaserScan(bytes, Dialect::kRos1));
  scan.stamp = StampOr(scan.stamp, received_s);
  const int expected = sensor::ExpectedBeamCount(scan);
  if (scan.size() > 1 && expected > 0 && std::abs(expected - scan.size()) == 1) {
    scan.angle_max =
        static_cast<float>(scan.angle_min + (scan.size() - 1.0) * scan.angle_increment);
  }
  RC_RETURN_IF_ERROR(sensor::ValidateLaserScan(scan));
  for (int i = 0; i < scan.size(); ++i) {
    float& r = scan.ranges[static_cast<size_t>(i)];
    if (!(r > 0) || !scan.IsReturn(i)) r = std::numeric_limits<float>::infinity();
  }
  return sensor::ToProto(scan);
}

Result<v1::Odometry> OdometryFromRos1(std::string_view bytes, double received_s) {
  RC_ASSIGN_OR_RETURN(sensor::Odometry odom, rosbag::DecodeOdometry(bytes, Dialect::kRos1));
  odom.stamp = StampOr(odom.stamp, received_s);
  RC_RETURN_IF_ERROR(sensor::ValidateOdometry(odom));
  return sensor::ToProto(odom);
}

Result<std::vector<v1::Odometry>> OdometryFromRos1Tf(std::string_view bytes,
                                                     const std::string& odom_frame,
                                                     const std::string& base_frame,
                                                     double received_s) {
  RC_ASSIGN_OR_RETURN(auto transforms, rosbag::DecodeTf(bytes, Dialect::kRos1));
  std::vector<v1::Odometry> out;
  for (const rosbag::Transform& t : transforms) {
    if (t.parent != odom_frame || t.child != base_frame) continue;
    const sensor::Odometry odom{StampOr(t.stamp, received_s), t.pose, std::nullopt};
    RC_RETURN_IF_ERROR(sensor::ValidateOdometry(odom));
    out.push_back(sensor::ToProto(odom));
  }
  return out;
}

Result<v1::Image> ImageFromRos1(std::string_view bytes, double received_s) {
  RC_ASSIGN_OR_RETURN(sensor::Image image, rosbag::DecodeImage(bytes, Dialect::kRos1));
  return Checked(std::move(image), received_s);
}

Result<v1::Image> CompressedImageFromRos1(std::string_view bytes, double received_s) {
  RC_ASSIGN_OR_RETURN(sensor::Image image, rosbag::DecodeCompressedImage(bytes, Dialect::kRos1));
  return Checked(std::move(image), received_s);
}

}  // namespace roomcat::ros_bridge
