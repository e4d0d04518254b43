#ifndef ROOMCAT_CLIENT_ROS_ROS_WIRE_H_
#define ROOMCAT_CLIENT_ROS_ROS_WIRE_H_

// A roscpp message's ROS 1 wire bytes, as a bag stores them, for
// ros_conversion.h. ROS 1's message headers need C++17 (they use
// std::allocator<void>::rebind, gone in C++20), so the files that include
// them are built as C++17 and meet the project's C++20 code only through
// bytes and roomcat.v1 protos.

#include <cstdint>
#include <string>

#include <ros/serialization.h>

namespace roomcat::ros_bridge {

template <typename M>
std::string Ros1Bytes(const M& msg) {
  const uint32_t n = ros::serialization::serializationLength(msg);
  std::string bytes(n, '\0');
  ros::serialization::OStream out(reinterpret_cast<uint8_t*>(bytes.data()), n);
  ros::serialization::serialize(out, msg);
  return bytes;
}

}  // namespace roomcat::ros_bridge

#endif  // ROOMCAT_CLIENT_ROS_ROS_WIRE_H_
