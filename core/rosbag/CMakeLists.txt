# ROS bags without ROS: the ROS 1 / CDR wire formats, the messages a room is
# made of, ROS 1 bag files, and a bag as a dataset room. rosbag2's sqlite3
# storage is in storage/ (core has no SQLite).
roomcat_core_library(roomcat_core_rosbag
  SOURCES
    messages.cc
    ros1_bag.cc
    room_import.cc
    wire.cc
  DEPS
    roomcat_core_common
    roomcat_core_sensor
    roomcat_core_sim
    roomcat_proto_msgs
    ${OpenCV_LIBS}
)
