<?xml version="1.0"?>
<package format="2">
  <name>roomcat_msgs</name>
  <version>0.1.0</version>
  <description>Messages and services of roomcat_ros_bridge (client/ros/README.md).</description>
  <maintainer email="roomcat@example.invalid">roomcat</maintainer>
  <license>proprietary</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
