#ifndef ROOMCAT_CLIENT_ROS_VISIT_STREAMER_H_
#define ROOMCAT_CLIENT_ROS_VISIT_STREAMER_H_

// A robot's room visits streamed to roomcatd's Session RPC as they happen,
// from one worker thread: the ROS callbacks only enqueue (Add* never block
// beyond a mutex), the worker orders scans after the odometry at their
// stamp, writes each message as it comes (client::SessionWriter), and when
// roomcatd goes away mid-visit reports the error and streams the visit again
// on a new session once it is back (up to session_attempts, as
// `roomcat categorize` retries). Knows nothing of ROS: the node
// (client/ros/bridge_node.h) converts messages and publishes the answers.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "client/roomcat_client.h"
#include "core/common/status.h"

namespace roomcat::ros_bridge {

struct StreamerOptions {
  std::string robot_id = "ros-bridge";  // SessionStart.robot_id (the token's robot)
  std::string dictionary_version;       // empty: the active one
  double room_timeout_s = 600;          // a visit ends itself after this long (0: never)
  // A scan waits at most this long (wall clock) for the odometry at its stamp,
  // so that roomcatd sees the odometry first, as `roomcat categorize` sends it.
  double odom_wait_s = 1.0;
  bool wait_for_odometry = true;  // false without an odometry source
  int session_attempts = 5;       // streams of one visit in all (>= 1)
  double retry_backoff_s = 1.0;   // before attempt k: (k - 1) * this, at most max_backoff_s
  double max_backoff_s = 10.0;
  int queue_limit = 10000;        // messages waiting for the worker; more are dropped
  uint32_t image_chunk_bytes = 64 << 10;
  // A camera publishes 15-30 frames a second; roomcatd takes at most
  // session_limits.max_images (200) per session, and the method votes over
  // 10-50 photos of a room. An image is sent only when its stamp is at least
  // this long after the last one sent (0: every image).
  double image_period_s = 3.0;
};

// One answer for the node to publish.
struct VisitAnswer {
  enum class State { kAccepted, kProgress, kFinal, kError };
  State state = State::kAccepted;
  std::string session_id;
  std::string label;
  std::string dictionary_version;       // kAccepted
  v1::Categorization categorization;    // kProgress, kFinal
  double end_to_answer_ms = 0;          // kFinal: `end` sent to the answer read
  std::string error;                    // kError
  bool retrying = false;                // kError: the visit will be streamed again
  int attempt = 1;
};

// What /diagnostics reports.
struct StreamerStats {
  bool room_open = false;
  std::string session_id;  // the open or last visit's
  std::string state = "idle";  // idle, streaming, finishing, retrying
  std::string last_error;
  int64_t scans_sent = 0, odometry_sent = 0, images_sent = 0;  // over all visits, first attempts
  int64_t scans_received = 0, images_received = 0;             // accepted into the open visit
  int64_t dropped_no_room = 0, dropped_out_of_order = 0, dropped_queue_full = 0;
  int64_t images_thinned = 0;  // within image_period_s of the last image sent
  int64_t rooms_finished = 0, rooms_failed = 0, retries = 0;
};

class VisitStreamer {
 public:
  enum class AddResult { kQueued, kNoRoom, kQueueFull };

  // `on_answer` runs on the worker or the stream's reader thread.
  VisitStreamer(std::unique_ptr<client::RoomcatClient> client, StreamerOptions options,
                std::function<void(const VisitAnswer&)> on_answer);
  ~VisitStreamer();  // Shutdown()
  VisitStreamer(const VisitStreamer&) = delete;
  VisitStreamer& operator=(const VisitStreamer&) = delete;

  // Opens a visit (FAILED_PRECONDITION when one is open); returns its
  // session id (`session_id`, or one made from the robot id and the time).
  Result<std::string> StartRoom(const std::string& label, const std::string& session_id);
  // Ends the open visit; the final answer follows on on_answer.
  Result<std::string> EndRoom();

  AddResult AddScan(v1::LaserScan scan);
  AddResult AddOdometry(v1::Odometry odometry);
  AddResult AddImage(v1::Image image);

  StreamerStats Stats() const;
  // Cancels the stream in flight and joins the worker. Idempotent.
  void Shutdown();

 private:
  struct Event;
  struct Visit;
  AddResult Enqueue(Event event, bool sensor);
  void Run();
  void Handle(Event& e);
  void Step();
  void FinishPrevious();
  void Send(Event item);
  bool Write(const Event& item);
  void Connect();
  void StreamBroken();
  void Failed(const Status& status);
  void FinishVisit();
  void CloseVisit(bool failed);
  void Publish(VisitAnswer answer);
  std::chrono::steady_clock::time_point NextWake() const;

  const StreamerOptions options_;
  std::unique_ptr<client::RoomcatClient> client_;
  const std::function<void(const VisitAnswer&)> on_answer_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Event> queue_;  // guarded by mutex_
  bool stop_ = false;        // guarded by mutex_
  bool room_open_ = false;   // guarded by mutex_: what the callbacks see
  StreamerStats stats_;      // guarded by mutex_

  std::unique_ptr<Visit> visit_;  // the worker's only
  std::thread worker_;
};

}  // namespace roomcat::ros_bridge

#endif  // ROOMCAT_CLIENT_ROS_VISIT_STREAMER_H_
