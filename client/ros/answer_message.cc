#include "client/ros/answer_message.h"

#include <ros/time.h>

namespace roomcat::ros_bridge {
namespace {

roomcat_msgs::CategoryDistribution ToRos(const v1::CategoryDistribution& d) {
  roomcat_msgs::CategoryDistribution out;
  for (const v1::CategoryProbability& p : d.probabilities()) {
    out.categories.push_back(p.category());
    out.probabilities.push_back(p.probability());
  }
  out.map_category = d.map_category();
  out.available = d.available();
  out.reason = d.reason();
  return out;
}

uint8_t StateOf(VisitAnswer::State s) {
  switch (s) {
    case VisitAnswer::State::kAccepted:
      return roomcat_msgs::RoomCategory::ACCEPTED;
    case VisitAnswer::State::kProgress:
      return roomcat_msgs::RoomCategory::PROGRESS;
    case VisitAnswer::State::kFinal:
      return roomcat_msgs::RoomCategory::FINAL;
    case VisitAnswer::State::kError:
      break;
  }
  return roomcat_msgs::RoomCategory::ERROR;
}

}  // namespace

roomcat_msgs::RoomCategory ToRosAnswer(const VisitAnswer& a, const std::string& robot_id) {
  roomcat_msgs::RoomCategory m;
  m.header.stamp = ros::Time::now();
  m.state = StateOf(a.state);
  m.robot_id = robot_id;
  m.session_id = a.session_id;
  m.label = a.label;
  m.dictionary_version = a.dictionary_version;
  const v1::Categorization& c = a.categorization;
  m.laser = ToRos(c.laser());
  m.vision = ToRos(c.vision());
  m.fused = ToRos(c.fused());
  m.lmvgs = c.lmvgs();
  m.images = c.images();
  m.latency_ms = c.latency_ms();
  m.end_to_answer_ms = a.end_to_answer_ms;
  m.laser_weight = c.laser_weight();
  m.warnings.assign(c.warnings().begin(), c.warnings().end());
  m.error = a.error;
  m.retrying = a.retrying;
  m.attempt = a.attempt;
  return m;
}

}  // namespace roomcat::ros_bridge
