// roomcat_ros_bridge: a robot's ROS 1 topics streamed to roomcatd room by
// room (client/ros/README.md).

#include <utility>

#include <ros/ros.h>

#include "client/ros/bridge_node.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "roomcat_ros_bridge");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  auto params = roomcat::ros_bridge::ReadParams(private_nh);
  if (!params.ok()) {
    ROS_FATAL("roomcat_ros_bridge: %s", params.status().ToString().c_str());
    return 2;
  }
  auto node = roomcat::ros_bridge::BridgeNode::Create(nh, private_nh, std::move(*params));
  if (!node.ok()) {
    ROS_FATAL("roomcat_ros_bridge: %s", node.status().ToString().c_str());
    return 2;
  }
  ros::spin();
  return 0;
}
