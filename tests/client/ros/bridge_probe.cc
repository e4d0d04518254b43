// The robot's side of the end-to-end test (bridge_e2e_test.py): a ROS node
// that calls roomcat_ros_bridge's services and reads what it publishes,
// driven by one command per stdin line, each answered by one stdout line
// starting with "probe: ":
//   start LABEL SESSION_ID  -> "started ID" (~start_room)
//   wait-scans N             -> "scans N" once /diagnostics says N scans were received
//   wait-error               -> "error TEXT" once an ERROR with retrying is published
//   end SCANS IMAGES         -> waits until /diagnostics says SCANS scans and IMAGES
//                               images were received in the open room, calls ~end_room, waits for the
//                               final answer -> "final JSON" (or "failed TEXT")
// Every wait is bounded by --timeout seconds ("timeout WHAT" then).
//   bridge_probe [--bridge /roomcat_ros_bridge] [--timeout 300]

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <roomcat_msgs/RoomCategory.h>
#include <roomcat_msgs/StartRoom.h>
#include <std_srvs/Trigger.h>

namespace {

std::mutex mutex;
std::condition_variable changed;
std::vector<roomcat_msgs::RoomCategory> answers;  // guarded by mutex
long scans_received = -1;                          // guarded by mutex: current_session's
long images_received = -1;                         // guarded by mutex: current_session's
std::string current_session;                       // guarded by mutex

std::string Json(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

std::string Json(const roomcat_msgs::CategoryDistribution& d) {
  std::ostringstream out;
  out.precision(17);
  out << "{\"map_category\": " << Json(d.map_category) << ", \"available\": "
      << (d.available ? "true" : "false") << ", \"probabilities\": {";
  for (size_t i = 0; i < d.categories.size(); ++i) {
    out << (i ? ", " : "") << Json(d.categories[i]) << ": " << d.probabilities[i];
  }
  out << "}}";
  return out.str();
}

std::string Json(const roomcat_msgs::RoomCategory& m, int progress, int errors) {
  std::ostringstream out;
  out.precision(17);
  out << "{\"session_id\": " << Json(m.session_id) << ", \"label\": " << Json(m.label)
      << ", \"dictionary_version\": " << Json(m.dictionary_version) << ", \"lmvgs\": " << m.lmvgs
      << ", \"images\": " << m.images << ", \"latency_ms\": " << m.latency_ms
      << ", \"end_to_answer_ms\": " << m.end_to_answer_ms << ", \"attempt\": " << m.attempt
      << ", \"progress_messages\": " << progress << ", \"error_messages\": " << errors
      << ", \"laser\": " << Json(m.laser) << ", \"vision\": " << Json(m.vision)
      << ", \"fused\": " << Json(m.fused) << "}";
  return out.str();
}

void OnAnswer(const roomcat_msgs::RoomCategory::ConstPtr& m) {
  std::lock_guard<std::mutex> lock(mutex);
  answers.push_back(*m);
  changed.notify_all();
}

void OnDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
  for (const auto& st : m->status) {
    std::string session;
    long scans = -1, images = -1;
    for (const auto& kv : st.values) {
      if (kv.key == "session_id") session = kv.value;
      if (kv.key == "scans_received") scans = std::stol(kv.value);
      if (kv.key == "images_received") images = std::stol(kv.value);
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (session.empty() || session != current_session) continue;  // another room's count
    scans_received = scans;
    images_received = images;
    changed.notify_all();
  }
}

// Protocol lines start with "probe: " (ROS logging writes to stdout too).
void Say(const std::string& line) {
  std::cout << "probe: " << line << std::endl;  // flushed: the driver waits for it
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "roomcat_bridge_probe", ros::init_options::AnonymousName);
  std::string bridge = "/roomcat_ros_bridge";
  double timeout_s = 300;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--bridge") bridge = argv[i + 1];
    if (a == "--timeout") timeout_s = std::stod(argv[i + 1]);
  }
  ros::NodeHandle nh;
  ros::Subscriber answers_sub = nh.subscribe(bridge + "/category", 1000, OnAnswer);
  ros::Subscriber diag_sub = nh.subscribe("/diagnostics", 100, OnDiagnostics);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const ros::Duration timeout(timeout_s);
  for (const char* srv : {"/start_room", "/end_room"}) {
    if (!ros::service::waitForService(bridge + srv, timeout)) {
      Say(std::string("timeout service ") + bridge + srv);
      return 1;
    }
  }
  const auto until = [&](auto pred) {
    std::unique_lock<std::mutex> lock(mutex);
    return changed.wait_for(lock, std::chrono::duration<double>(timeout_s), pred);
  };
  std::string session_id;
  size_t first_answer = 0;  // answers of the current room start here
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream in(line);
    std::string cmd;
    in >> cmd;
    if (cmd == "start") {
      roomcat_msgs::StartRoom srv;
      in >> srv.request.label >> srv.request.session_id;
      {
        std::lock_guard<std::mutex> lock(mutex);
        first_answer = answers.size();
      }
      if (!ros::service::call(bridge + "/start_room", srv) || !srv.response.success) {
        Say("failed start_room: " + srv.response.message);
        return 1;
      }
      session_id = srv.response.session_id;
      {
        std::lock_guard<std::mutex> lock(mutex);
        current_session = session_id;
        scans_received = images_received = -1;
      }
      Say("started " + session_id);
    } else if (cmd == "wait-scans") {
      long scans = 0;
      in >> scans;
      const bool ok = until([&] { return scans_received >= scans; });
      Say(ok ? "scans " + std::to_string(scans) : "timeout " + std::to_string(scans) + " scans");
      if (!ok) return 1;
    } else if (cmd == "wait-error") {
      std::string error;
      const bool ok = until([&] {
        for (size_t i = first_answer; i < answers.size(); ++i) {
          if (answers[i].state == roomcat_msgs::RoomCategory::ERROR && answers[i].retrying) {
            error = answers[i].error;
            return true;
          }
        }
        return false;
      });
      Say(ok ? "error " + error : "timeout an ERROR state");
      if (!ok) return 1;
    } else if (cmd == "end") {
      long scans = 0, images = 0;
      in >> scans >> images;
      if (!until([&] { return scans_received >= scans && images_received >= images; })) {
        Say("timeout " + std::to_string(scans) + " scans and " + std::to_string(images) +
            " images received (diagnostics say " + std::to_string(scans_received) + " and " +
            std::to_string(images_received) + ")");
        return 1;
      }
      std_srvs::Trigger srv;
      if (!ros::service::call(bridge + "/end_room", srv) || !srv.response.success) {
        Say("failed end_room: " + srv.response.message);
        return 1;
      }
      roomcat_msgs::RoomCategory final_answer;
      int progress = 0, errors = 0;
      bool failed = false;
      const bool ok = until([&] {
        progress = errors = 0;
        for (size_t i = first_answer; i < answers.size(); ++i) {
          const auto& a = answers[i];
          if (a.session_id != session_id) continue;
          if (a.state == roomcat_msgs::RoomCategory::PROGRESS) ++progress;
          if (a.state == roomcat_msgs::RoomCategory::ERROR) ++errors;
          if (a.state == roomcat_msgs::RoomCategory::FINAL ||
              (a.state == roomcat_msgs::RoomCategory::ERROR && !a.retrying)) {
            final_answer = a;
            failed = a.state != roomcat_msgs::RoomCategory::FINAL;
            return true;
          }
        }
        return false;
      });
      if (!ok) {
        Say("timeout the final answer");
        return 1;
      }
      Say(failed ? "failed " + final_answer.error : "final " + Json(final_answer, progress, errors));
    } else if (cmd == "quit") {
      break;
    } else {
      Say("unknown command " + cmd);
      return 1;
    }
  }
  spinner.stop();
  return 0;
}
