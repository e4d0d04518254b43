#ifndef ROOMCAT_CLIENT_ROS_ROS_CONVERSION_H_
#define ROOMCAT_CLIENT_ROS_ROS_CONVERSION_H_

// ROS 1 messages → the project's sensor messages, by the rules the bag
// importer applies (core/rosbag/room_import.h): a message's ROS 1 wire bytes
// (ros_wire.h) are read by core/rosbag's decoders into core/sensor types,
// fixed as below, and given as the roomcat.v1 protos the Session stream
// carries. So a live topic and a bag of it give the same records. Stamps are
// the header's (ROS time, not the wall clock); a zero header stamp takes
// `received_s`, as the importer takes the bag time.
// C++17-includable (no core/sensor header): the ROS side is built as C++17.

#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"
#include "roomcat/v1/sensor.pb.h"

namespace roomcat::ros_bridge {

// sensor_msgs/LaserScan. No-return beams (0, NaN, ±inf, outside
// [range_min, range_max]) become +inf; a scan whose angles imply one beam
// more or less than it has (360 beams over [0, 2π]) gets the angle_max its
// ranges imply. INVALID_ARGUMENT when the geometry is unusable
// (sensor::ValidateLaserScan) or the bytes do not decode.
Result<v1::LaserScan> ScanFromRos1(std::string_view bytes, double received_s);

// nav_msgs/Odometry: x, y and the yaw of the orientation.
Result<v1::Odometry> OdometryFromRos1(std::string_view bytes, double received_s);

// tf2_msgs/TFMessage: its odom_frame -> base_frame transforms as odometry
// (frames compared without a leading '/').
Result<std::vector<v1::Odometry>> OdometryFromRos1Tf(std::string_view bytes,
                                                     const std::string& odom_frame,
                                                     const std::string& base_frame,
                                                     double received_s);

// sensor_msgs/Image: raw pixels (width, height, encoding, step).
Result<v1::Image> ImageFromRos1(std::string_view bytes, double received_s);
// sensor_msgs/CompressedImage: JPEG or PNG, told by the payload's magic bytes.
Result<v1::Image> CompressedImageFromRos1(std::string_view bytes, double received_s);

}  // namespace roomcat::ros_bridge

#endif  // ROOMCAT_CLIENT_ROS_ROS_CONVERSION_H_
