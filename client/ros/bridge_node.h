#ifndef ROOMCAT_CLIENT_ROS_BRIDGE_NODE_H_
#define ROOMCAT_CLIENT_ROS_BRIDGE_NODE_H_

// roomcat_ros_bridge: one node that owns its subscriptions, services and
// publishers (client/ros/README.md). Callbacks convert and enqueue only; a
// VisitStreamer worker talks to roomcatd.

#include <cstdint>
#include <memory>
#include <string>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <roomcat_msgs/StartRoom.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>

#include "client/roomcat_client.h"
#include "client/ros/visit_streamer.h"
#include "core/common/status.h"

namespace roomcat::ros_bridge {

// Every parameter of the node (private namespace, `_name:=value`), read once.
struct BridgeParams {
  client::ClientOptions client;  // server_address, token / token_file, tls_ca_file, deadline_s
  StreamerOptions streamer;      // robot_id, room_timeout_s, session_attempts, ...
  std::string scan_topic = "scan";
  // "topic": nav_msgs/Odometry on odom_topic; "tf": odom_frame -> base_frame
  // from tf_topic; "none": no odometry (scans are not held for it).
  std::string odom_source = "topic";
  std::string odom_topic = "odom";
  std::string tf_topic = "/tf";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string image_topic;             // sensor_msgs/Image; empty: none
  std::string compressed_image_topic;  // sensor_msgs/CompressedImage; empty: none
  int queue_size = 200;                // each subscription's
  double diagnostics_period_s = 1.0;
};

// Reads and checks the parameters; INVALID_ARGUMENT names the bad one.
Result<BridgeParams> ReadParams(const ros::NodeHandle& private_nh);

class BridgeNode {
 public:
  // Subscribes, advertises and starts the worker.
  static Result<std::unique_ptr<BridgeNode>> Create(ros::NodeHandle nh, ros::NodeHandle private_nh,
                                                    BridgeParams params);
  ~BridgeNode();  // the worker is joined before the subscriptions go

 private:
  BridgeNode(ros::NodeHandle nh, ros::NodeHandle private_nh, BridgeParams params);
  void OnScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void OnOdometry(const nav_msgs::Odometry::ConstPtr& msg);
  void OnTf(const tf2_msgs::TFMessage::ConstPtr& msg);
  void OnImage(const sensor_msgs::Image::ConstPtr& msg);
  void OnCompressedImage(const sensor_msgs::CompressedImage::ConstPtr& msg);
  bool OnStartRoom(roomcat_msgs::StartRoom::Request& req, roomcat_msgs::StartRoom::Response& res);
  bool OnEndRoom(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void PublishDiagnostics(const ros::TimerEvent& event);
  // Counts and warns (throttled) about a message that did not convert.
  template <typename T>
  bool Converted(const Result<T>& r, const char* what);
  // Warns (throttled) about what the streamer refused: no room open, queue full.
  void Added(VisitStreamer::AddResult r, const char* what);

  ros::NodeHandle nh_, private_nh_;
  const BridgeParams params_;
  ros::Publisher answers_, diagnostics_;
  std::unique_ptr<VisitStreamer> streamer_;
  ros::Subscriber scan_sub_, odom_sub_, image_sub_, compressed_sub_;
  ros::ServiceServer start_srv_, end_srv_;
  ros::Timer diagnostics_timer_;
  int64_t dropped_invalid_ = 0;  // messages that did not convert; callback thread only
};

}  // namespace roomcat::ros_bridge

#endif  // ROOMCAT_CLIENT_ROS_BRIDGE_NODE_H_
