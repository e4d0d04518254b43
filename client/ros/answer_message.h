#ifndef ROOMCAT_CLIENT_ROS_ANSWER_MESSAGE_H_
#define ROOMCAT_CLIENT_ROS_ANSWER_MESSAGE_H_

// roomcatd's answers as roomcat_msgs/RoomCategory (client/ros/roomcat_msgs).

#include <string>

#include <roomcat_msgs/RoomCategory.h>

#include "client/ros/visit_streamer.h"

namespace roomcat::ros_bridge {

roomcat_msgs::RoomCategory ToRosAnswer(const VisitAnswer& answer, const std::string& robot_id);

}  // namespace roomcat::ros_bridge

#endif  // ROOMCAT_CLIENT_ROS_ANSWER_MESSAGE_H_
