#include "client/ros/bridge_node.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <utility>

#include "client/ros/answer_message.h"
#include "client/ros/ros_conversion.h"
#include "client/ros/ros_wire.h"

namespace roomcat::ros_bridge {
namespace {

// How often a repeated warning is logged at most.
constexpr double kWarnEveryS = 5.0;

std::string Trimmed(std::string s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

diagnostic_msgs::KeyValue Value(const std::string& key, const std::string& value) {
  diagnostic_msgs::KeyValue kv;
  kv.key = key;
  kv.value = value;
  return kv;
}

}  // namespace

Result<BridgeParams> ReadParams(const ros::NodeHandle& nh) {
  BridgeParams p;
  client::ClientOptions& c = p.client;
  StreamerOptions& s = p.streamer;
  nh.param<std::string>("server_address", c.address, c.address);
  nh.param<std::string>("token", c.token, "");
  std::string token_file;
  nh.param<std::string>("token_file", token_file, "");
  nh.param<std::string>("tls_ca_file", c.tls_ca_path, "");
  nh.param("deadline_s", c.deadline_s, c.deadline_s);
  // A visit lasts as long as the robot stays: no deadline unless one is set.
  nh.param("session_deadline_s", c.long_call_deadline_s, 0.0);
  // A restarted roomcatd is noticed within a second or two, not gRPC's 120 s.
  nh.param("reconnect_backoff_ms", c.max_reconnect_backoff_ms, 1000);
  c.initial_reconnect_backoff_ms = std::min(c.max_reconnect_backoff_ms, 250);

  nh.param<std::string>("robot_id", s.robot_id, s.robot_id);
  nh.param<std::string>("dictionary_version", s.dictionary_version, "");
  nh.param("room_timeout_s", s.room_timeout_s, s.room_timeout_s);
  nh.param("odom_wait_s", s.odom_wait_s, s.odom_wait_s);
  nh.param("session_attempts", s.session_attempts, s.session_attempts);
  nh.param("retry_backoff_s", s.retry_backoff_s, s.retry_backoff_s);
  nh.param("max_backoff_s", s.max_backoff_s, s.max_backoff_s);
  nh.param("queue_limit", s.queue_limit, s.queue_limit);
  nh.param("image_period_s", s.image_period_s, s.image_period_s);
  int chunk = static_cast<int>(s.image_chunk_bytes);
  nh.param("image_chunk_bytes", chunk, chunk);

  nh.param<std::string>("scan_topic", p.scan_topic, p.scan_topic);
  nh.param<std::string>("odom_source", p.odom_source, p.odom_source);
  nh.param<std::string>("odom_topic", p.odom_topic, p.odom_topic);
  nh.param<std::string>("tf_topic", p.tf_topic, p.tf_topic);
  nh.param<std::string>("odom_frame", p.odom_frame, p.odom_frame);
  nh.param<std::string>("base_frame", p.base_frame, p.base_frame);
  nh.param<std::string>("image_topic", p.image_topic, "");
  nh.param<std::string>("compressed_image_topic", p.compressed_image_topic, "");
  nh.param("queue_size", p.queue_size, p.queue_size);
  nh.param("diagnostics_period_s", p.diagnostics_period_s, p.diagnostics_period_s);

  if (!token_file.empty()) {
    if (!c.token.empty()) return InvalidArgumentError("~token and ~token_file: give one");
    std::ifstream in(token_file);
    if (!in) return NotFoundError("~token_file: cannot read " + token_file);
    std::ostringstream text;
    text << in.rdbuf();
    c.token = Trimmed(text.str());
    if (c.token.empty()) return InvalidArgumentError("~token_file " + token_file + " is empty");
  }
  if (p.odom_source != "topic" && p.odom_source != "tf" && p.odom_source != "none") {
    return InvalidArgumentError("~odom_source must be topic, tf or none, got '" + p.odom_source +
                                "'");
  }
  if (p.scan_topic.empty()) return InvalidArgumentError("~scan_topic is empty");
  if (s.robot_id.empty()) return InvalidArgumentError("~robot_id is empty");
  if (!(s.room_timeout_s >= 0)) return InvalidArgumentError("~room_timeout_s must be >= 0");
  if (!(s.odom_wait_s >= 0)) return InvalidArgumentError("~odom_wait_s must be >= 0");
  if (s.session_attempts < 1) return InvalidArgumentError("~session_attempts must be >= 1");
  if (!(s.retry_backoff_s >= 0) || !(s.max_backoff_s >= 0)) {
    return InvalidArgumentError("~retry_backoff_s and ~max_backoff_s must be >= 0");
  }
  if (s.queue_limit < 1) return InvalidArgumentError("~queue_limit must be >= 1");
  if (!(s.image_period_s >= 0)) return InvalidArgumentError("~image_period_s must be >= 0");
  if (chunk < 1) return InvalidArgumentError("~image_chunk_bytes must be >= 1");
  s.image_chunk_bytes = static_cast<uint32_t>(chunk);
  if (p.queue_size < 1) return InvalidArgumentError("~queue_size must be >= 1");
  if (!(p.diagnostics_period_s > 0)) return InvalidArgumentError("~diagnostics_period_s must be > 0");
  if (!(c.long_call_deadline_s >= 0)) return InvalidArgumentError("~session_deadline_s must be >= 0");
  if (c.max_reconnect_backoff_ms < 1) return InvalidArgumentError("~reconnect_backoff_ms must be >= 1");
  s.wait_for_odometry = p.odom_source != "none";
  return p;
}

Result<std::unique_ptr<BridgeNode>> BridgeNode::Create(ros::NodeHandle nh,
                                                       ros::NodeHandle private_nh,
                                                       BridgeParams params) {
  // Checks the address and reads the TLS file now, so a typo fails at start.
  RC_RETURN_IF_ERROR(client::RoomcatClient::Connect(params.client).status());
  return std::unique_ptr<BridgeNode>(
      new BridgeNode(std::move(nh), std::move(private_nh), std::move(params)));
}

BridgeNode::BridgeNode(ros::NodeHandle nh, ros::NodeHandle private_nh, BridgeParams params)
    : nh_(std::move(nh)), private_nh_(std::move(private_nh)), params_(std::move(params)) {
  answers_ = private_nh_.advertise<roomcat_msgs::RoomCategory>("category", 20);
  diagnostics_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  auto client = client::RoomcatClient::Connect(params_.client);
  const std::string robot_id = params_.streamer.robot_id;
  streamer_ = std::make_unique<VisitStreamer>(
      std::move(*client), params_.streamer, [this, robot_id](const VisitAnswer& a) {
        if (a.state == VisitAnswer::State::kError) {
          ROS_WARN("room %s: %s%s", a.session_id.c_str(), a.error.c_str(),
                   a.retrying ? " (streaming the visit again)" : " (visit given up)");
        } else if (a.state == VisitAnswer::State::kFinal) {
          ROS_INFO("room %s: %s (laser %s, vision %s, dictionary %s)", a.session_id.c_str(),
                   a.categorization.fused().map_category().c_str(),
                   a.categorization.laser().map_category().c_str(),
                   a.categorization.vision().map_category().c_str(),
                   a.dictionary_version.c_str());
        }
        answers_.publish(ToRosAnswer(a, robot_id));
      });
  const int q = params_.queue_size;
  scan_sub_ = nh_.subscribe(params_.scan_topic, q, &BridgeNode::OnScan, this);
  if (params_.odom_source == "topic") {
    odom_sub_ = nh_.subscribe(params_.odom_topic, q, &BridgeNode::OnOdometry, this);
  } else if (params_.odom_source == "tf") {
    odom_sub_ = nh_.subscribe(params_.tf_topic, q, &BridgeNode::OnTf, this);
  }
  if (!params_.image_topic.empty()) {
    image_sub_ = nh_.subscribe(params_.image_topic, q, &BridgeNode::OnImage, this);
  }
  if (!params_.compressed_image_topic.empty()) {
    compressed_sub_ =
        nh_.subscribe(params_.compressed_image_topic, q, &BridgeNode::OnCompressedImage, this);
  }
  start_srv_ = private_nh_.advertiseService("start_room", &BridgeNode::OnStartRoom, this);
  end_srv_ = private_nh_.advertiseService("end_room", &BridgeNode::OnEndRoom, this);
  diagnostics_timer_ = nh_.createTimer(ros::Duration(params_.diagnostics_period_s),
                                       &BridgeNode::PublishDiagnostics, this);
  ROS_INFO("roomcat_ros_bridge: roomcatd at %s, robot %s, scans on %s, odometry from %s",
           params_.client.address.c_str(), robot_id.c_str(),
           scan_sub_.getTopic().c_str(),
           params_.odom_source == "none" ? "nowhere"
                                         : odom_sub_.getTopic().c_str());
}

BridgeNode::~BridgeNode() {
  // No callback may reach a stopped streamer: subscriptions first.
  scan_sub_.shutdown();
  odom_sub_.shutdown();
  image_sub_.shutdown();
  compressed_sub_.shutdown();
  streamer_->Shutdown();
}

void BridgeNode::Added(VisitStreamer::AddResult r, const char* what) {
  if (r == VisitStreamer::AddResult::kNoRoom) {
    ROS_WARN_THROTTLE(kWarnEveryS, "%s without a started room dropped (%ld so far): call ~start_room",
                      what, static_cast<long>(streamer_->Stats().dropped_no_room));
  } else if (r == VisitStreamer::AddResult::kQueueFull) {
    ROS_WARN_THROTTLE(kWarnEveryS, "%s dropped: %d messages wait for roomcatd (~queue_limit)", what,
                      params_.streamer.queue_limit);
  }
}

template <typename T>
bool BridgeNode::Converted(const Result<T>& r, const char* what) {
  if (r.ok()) return true;
  ++dropped_invalid_;
  ROS_WARN_THROTTLE(kWarnEveryS, "%s dropped: %s", what, r.status().ToString().c_str());
  return false;
}

void BridgeNode::OnScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  auto scan = ScanFromRos1(Ros1Bytes(*msg), ros::Time::now().toSec());
  if (Converted(scan, "scan")) Added(streamer_->AddScan(std::move(*scan)), "scan");
}

void BridgeNode::OnOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
  auto odom = OdometryFromRos1(Ros1Bytes(*msg), ros::Time::now().toSec());
  // Odometry without a room is not worth a warning.
  if (Converted(odom, "odometry")) streamer_->AddOdometry(std::move(*odom));
}

void BridgeNode::OnTf(const tf2_msgs::TFMessage::ConstPtr& msg) {
  auto odom = OdometryFromRos1Tf(Ros1Bytes(*msg), params_.odom_frame, params_.base_frame,
                                 ros::Time::now().toSec());
  if (!Converted(odom, "tf odometry")) return;
  for (v1::Odometry& o : *odom) streamer_->AddOdometry(std::move(o));
}

void BridgeNode::OnImage(const sensor_msgs::Image::ConstPtr& msg) {
  auto image = ImageFromRos1(Ros1Bytes(*msg), ros::Time::now().toSec());
  if (Converted(image, "image")) Added(streamer_->AddImage(std::move(*image)), "image");
}

void BridgeNode::OnCompressedImage(const sensor_msgs::CompressedImage::ConstPtr& msg) {
  auto image = CompressedImageFromRos1(Ros1Bytes(*msg), ros::Time::now().toSec());
  if (Converted(image, "image")) Added(streamer_->AddImage(std::move(*image)), "image");
}

bool BridgeNode::OnStartRoom(roomcat_msgs::StartRoom::Request& req,
                             roomcat_msgs::StartRoom::Response& res) {
  auto id = streamer_->StartRoom(req.label, req.session_id);
  res.success = id.ok();
  res.session_id = id.ok() ? *id : "";
  res.message = id.ok() ? "room " + *id + " started" : id.status().message();
  ROS_INFO("~start_room: %s", res.message.c_str());
  return true;
}

bool BridgeNode::OnEndRoom(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  auto id = streamer_->EndRoom();
  res.success = id.ok();
  res.message = id.ok() ? "room " + *id + " ended: the final answer follows on " +
                              answers_.getTopic()
                        : id.status().message();
  ROS_INFO("~end_room: %s", res.message.c_str());
  return true;
}

void BridgeNode::PublishDiagnostics(const ros::TimerEvent&) {
  const StreamerStats s = streamer_->Stats();
  diagnostic_msgs::DiagnosticStatus st;
  st.name = ros::this_node::getName() + ": roomcatd session";
  st.hardware_id = params_.client.address;
  if (s.state == "retrying") {
    st.level = diagnostic_msgs::DiagnosticStatus::ERROR;
    st.message = "roomcatd unreachable, retrying: " + s.last_error;
  } else if (s.dropped_out_of_order + s.dropped_queue_full + dropped_invalid_ > 0 ||
             s.rooms_failed > 0) {
    st.level = diagnostic_msgs::DiagnosticStatus::WARN;
    st.message = s.state + (s.last_error.empty() ? "" : "; last error: " + s.last_error);
  } else {
    st.level = diagnostic_msgs::DiagnosticStatus::OK;
    st.message = s.state;
  }
  st.values = {Value("state", s.state),
               Value("room_open", s.room_open ? "true" : "false"),
               Value("session_id", s.session_id),
               Value("scans_received", std::to_string(s.scans_received)),
               Value("images_received", std::to_string(s.images_received)),
               Value("scans_sent", std::to_string(s.scans_sent)),
               Value("odometry_sent", std::to_string(s.odometry_sent)),
               Value("images_sent", std::to_string(s.images_sent)),
               Value("dropped_no_room", std::to_string(s.dropped_no_room)),
               Value("dropped_out_of_order", std::to_string(s.dropped_out_of_order)),
               Value("images_thinned", std::to_string(s.images_thinned)),
               Value("dropped_queue_full", std::to_string(s.dropped_queue_full)),
               Value("dropped_invalid", std::to_string(dropped_invalid_)),
               Value("rooms_finished", std::to_string(s.rooms_finished)),
               Value("rooms_failed", std::to_string(s.rooms_failed)),
               Value("retries", std::to_string(s.retries)),
               Value("last_error", s.last_error)};
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  array.status.push_back(std::move(st));
  diagnostics_.publish(array);
}

}  // namespace roomcat::ros_bridge
