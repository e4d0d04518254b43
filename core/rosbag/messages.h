#ifndef ROOMCAT_CORE_ROSBAG_MESSAGES_H_
#define ROOMCAT_CORE_ROSBAG_MESSAGES_H_

// The ROS messages a room is made of, decoded into core/sensor's types and
// encoded back, in either serialization (core/rosbag/wire.h):
//   sensor_msgs/LaserScan, nav_msgs/Odometry, tf2_msgs/TFMessage,
//   sensor_msgs/Image, sensor_msgs/CompressedImage.
// ROS 1 and ROS 2 lay these out alike, except the header (ROS 1 has a
// sequence number and an unsigned seconds field) and the type names
// ("sensor_msgs/LaserScan" vs "sensor_msgs/msg/LaserScan").

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"
#include "core/rosbag/wire.h"
#include "core/sensor/sensor_types.h"

namespace roomcat::rosbag {

enum class MessageKind { kLaserScan, kOdometry, kTf, kImage, kCompressedImage, kOther };

// Either spelling of the type name; kOther for anything else.
MessageKind KindOfType(std::string_view type);
// The type name in a dialect's spelling ("sensor_msgs/msg/LaserScan" for CDR).
std::string TypeName(MessageKind kind, Dialect dialect);
// What the kind is called in messages to the user ("sensor_msgs/LaserScan").
std::string KindName(MessageKind kind);

// One geometry_msgs/TransformStamped, planar parts kept.
struct Transform {
  double stamp = 0.0;
  std::string parent;  // header.frame_id, without a leading '/'
  std::string child;   // child_frame_id, without a leading '/'
  sensor::Pose2D pose;  // translation x, y and yaw of the rotation
};

// Decoders: the message's header stamp becomes the record's stamp.
Result<sensor::LaserScan> DecodeLaserScan(std::string_view bytes, Dialect dialect);
// Position x, y and the rotation's yaw (the covariance is not kept).
Result<sensor::Odometry> DecodeOdometry(std::string_view bytes, Dialect dialect,
                                        std::string* frame_id = nullptr,
                                        std::string* child_frame_id = nullptr);
Result<std::vector<Transform>> DecodeTf(std::string_view bytes, Dialect dialect);
// Raw pixels: Image with width/height/encoding/step.
Result<sensor::Image> DecodeImage(std::string_view bytes, Dialect dialect);
// Encoded: format "jpeg" or "png" from the payload's magic bytes.
Result<sensor::Image> DecodeCompressedImage(std::string_view bytes, Dialect dialect);

std::string EncodeLaserScan(const sensor::LaserScan& scan, Dialect dialect,
                            std::string_view frame_id);
std::string EncodeOdometry(const sensor::Odometry& odometry, Dialect dialect,
                           std::string_view frame_id, std::string_view child_frame_id);
std::string EncodeTf(const std::vector<Transform>& transforms, Dialect dialect);
// An encoded image as sensor_msgs/CompressedImage (format "jpeg" / "png").
std::string EncodeCompressedImage(const sensor::Image& image, double stamp, Dialect dialect,
                                  std::string_view frame_id);
// A raw image as sensor_msgs/Image.
std::string EncodeImage(const sensor::Image& image, double stamp, Dialect dialect,
                        std::string_view frame_id);

// Seconds to nanoseconds, exact to the nanosecond for epoch stamps.
int64_t StampToNanos(double stamp);

// ROS 1 connection headers carry the message's MD5 and definition.
std::string Ros1Md5(MessageKind kind);
std::string Ros1Definition(MessageKind kind);

}  // namespace roomcat::rosbag

#endif  // ROOMCAT_CORE_ROSBAG_MESSAGES_H_
