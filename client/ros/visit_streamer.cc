#include "client/ros/visit_streamer.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <utility>
#include <vector>

namespace roomcat::ros_bridge {
namespace {

using Clock = std::chrono::steady_clock;

Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double StampOf(const v1::Header& h) { return h.stamp().sec() + 1e-9 * h.stamp().nanosec(); }

}  // namespace

struct VisitStreamer::Event {
  enum class Kind { kStart, kScan, kOdometry, kImage, kEnd };
  Kind kind = Kind::kScan;
  v1::SessionRequest message;  // kScan, kOdometry
  v1::Image image;             // kImage
  std::string image_id;        // kImage, set when sent
  double stamp = 0;
  Clock::time_point arrived;
  std::string label, session_id;  // kStart
};

struct VisitStreamer::Visit {
  std::string session_id;
  std::string label;
  Clock::time_point started;
  std::vector<Event> history;  // every message sent, replayed on a new stream
  std::deque<Event> held_scans;  // waiting for the odometry at their stamp
  double last_scan_stamp = -1, last_odom_stamp = -1;
  double last_image_stamp = 0;
  int images = 0;
  int attempt = 1;
  std::unique_ptr<client::SessionWriter> writer;
  Clock::time_point retry_at;
  bool ending = false;
  bool failed_attempt = false;  // this attempt's messages are not counted again
};

VisitStreamer::VisitStreamer(std::unique_ptr<client::RoomcatClient> client,
                             StreamerOptions options,
                             std::function<void(const VisitAnswer&)> on_answer)
    : options_(std::move(options)), client_(std::move(client)), on_answer_(std::move(on_answer)) {
  worker_ = std::thread([this] { Run(); });
}

VisitStreamer::~VisitStreamer() { Shutdown(); }

void VisitStreamer::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  client_->CancelAll();  // a Finish waiting on roomcatd returns now
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

Result<std::string> VisitStreamer::StartRoom(const std::string& label,
                                             const std::string& session_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (stop_) return FailedPreconditionError("the bridge is shutting down");
  if (room_open_) {
    return FailedPreconditionError("room " + stats_.session_id + " is open: end it first");
  }
  Event e;
  e.kind = Event::Kind::kStart;
  e.label = label;
  e.session_id = !session_id.empty()
                     ? session_id
                     : options_.robot_id + "-" +
                           std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                              std::chrono::system_clock::now().time_since_epoch())
                                              .count());
  room_open_ = true;
  stats_.room_open = true;
  stats_.session_id = e.session_id;
  stats_.scans_received = 0;
  stats_.images_received = 0;
  const std::string id = e.session_id;
  queue_.push_back(std::move(e));
  wake_.notify_one();
  return id;
}

Result<std::string> VisitStreamer::EndRoom() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!room_open_) return FailedPreconditionError("no room is open: start one first");
  room_open_ = false;
  stats_.room_open = false;
  Event e;
  e.kind = Event::Kind::kEnd;
  queue_.push_back(std::move(e));
  wake_.notify_one();
  return stats_.session_id;
}

VisitStreamer::AddResult VisitStreamer::Enqueue(Event event, bool sensor) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!room_open_) {
    if (sensor) ++stats_.dropped_no_room;
    return AddResult::kNoRoom;
  }
  if (static_cast<int>(queue_.size()) >= options_.queue_limit) {
    ++stats_.dropped_queue_full;
    return AddResult::kQueueFull;
  }
  if (event.kind == Event::Kind::kScan) ++stats_.scans_received;
  if (event.kind == Event::Kind::kImage) ++stats_.images_received;
  event.arrived = Clock::now();
  queue_.push_back(std::move(event));
  wake_.notify_one();
  return AddResult::kQueued;
}

VisitStreamer::AddResult VisitStreamer::AddScan(v1::LaserScan scan) {
  Event e;
  e.kind = Event::Kind::kScan;
  e.stamp = StampOf(scan.header());
  *e.message.mutable_scan() = std::move(scan);
  return Enqueue(std::move(e), /*sensor=*/true);
}

VisitStreamer::AddResult VisitStreamer::AddOdometry(v1::Odometry odometry) {
  Event e;
  e.kind = Event::Kind::kOdometry;
  e.stamp = StampOf(odometry.header());
  *e.message.mutable_odometry() = std::move(odometry);
  return Enqueue(std::move(e), /*sensor=*/false);
}

VisitStreamer::AddResult VisitStreamer::AddImage(v1::Image image) {
  Event e;
  e.kind = Event::Kind::kImage;
  e.stamp = StampOf(image.header());
  e.image = std::move(image);
  return Enqueue(std::move(e), /*sensor=*/true);
}

StreamerStats VisitStreamer::Stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void VisitStreamer::Run() {
  for (;;) {
    std::deque<Event> batch;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_until(lock, NextWake(), [&] { return stop_ || !queue_.empty(); });
      if (stop_) break;
      batch.swap(queue_);
    }
    for (Event& e : batch) Handle(e);
    Step();
  }
  if (visit_ && visit_->writer) visit_->writer->Cancel();
  visit_.reset();
}

Clock::time_point VisitStreamer::NextWake() const {
  Clock::time_point at = Clock::now() + std::chrono::seconds(1);
  if (!visit_) return at;
  if (!visit_->held_scans.empty()) {
    at = std::min(at, visit_->held_scans.front().arrived + Seconds(options_.odom_wait_s));
  }
  if (!visit_->writer) at = std::min(at, visit_->retry_at);
  if (options_.room_timeout_s > 0 && !visit_->ending) {
    at = std::min(at, visit_->started + Seconds(options_.room_timeout_s));
  }
  return at;
}

void VisitStreamer::Handle(Event& e) {
  if (e.kind == Event::Kind::kStart) {
    FinishPrevious();
    if (visit_) return;  // shutting down
    visit_ = std::make_unique<Visit>();
    visit_->session_id = e.session_id;
    visit_->label = e.label;
    visit_->started = Clock::now();
    visit_->retry_at = visit_->started;
    return;
  }
  if (!visit_) return;
  auto drop = [&] {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.dropped_out_of_order;
  };
  switch (e.kind) {
    case Event::Kind::kScan:
      // roomcatd refuses a scan older than the one before (INVALID_ARGUMENT).
      if (e.stamp < visit_->last_scan_stamp) return drop();
      visit_->last_scan_stamp = e.stamp;
      visit_->held_scans.push_back(std::move(e));
      return;
    case Event::Kind::kOdometry:
      if (e.stamp < visit_->last_odom_stamp) return drop();
      visit_->last_odom_stamp = e.stamp;
      return Send(std::move(e));
    case Event::Kind::kImage:
      if (visit_->images > 0 && e.stamp - visit_->last_image_stamp < options_.image_period_s) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++stats_.images_thinned;
        return;
      }
      visit_->last_image_stamp = e.stamp;
      e.image_id = "img" + std::to_string(visit_->images++);
      return Send(std::move(e));
    case Event::Kind::kEnd:
      visit_->ending = true;
      return;
    case Event::Kind::kStart:
      return;
  }
}

void VisitStreamer::FinishPrevious() {
  // The visit before, ended but not answered yet, is answered (or given up)
  // before the next one starts.
  while (visit_) {
    Step();
    if (!visit_) return;
    std::unique_lock<std::mutex> lock(mutex_);
    if (wake_.wait_until(lock, NextWake(), [&] { return stop_; })) return;
  }
}

void VisitStreamer::Step() {
  if (!visit_) return;
  const auto now = Clock::now();
  if (options_.room_timeout_s > 0 && !visit_->ending &&
      now >= visit_->started + Seconds(options_.room_timeout_s)) {
    std::lock_guard<std::mutex> lock(mutex_);
    room_open_ = false;
    stats_.room_open = false;
    visit_->ending = true;  // the room timeout ends the visit as ~end_room would
  }
  // Scans go out after the odometry at their stamp (or once they waited long enough).
  while (visit_ && !visit_->held_scans.empty()) {
    const Event& s = visit_->held_scans.front();
    const bool ready = !options_.wait_for_odometry || visit_->last_odom_stamp >= s.stamp ||
                       now >= s.arrived + Seconds(options_.odom_wait_s) || visit_->ending;
    if (!ready) break;
    Event scan = std::move(visit_->held_scans.front());
    visit_->held_scans.pop_front();
    Send(std::move(scan));
  }
  if (visit_ && !visit_->writer && Clock::now() >= visit_->retry_at) Connect();
  if (visit_ && visit_->writer && visit_->ending && visit_->held_scans.empty()) FinishVisit();
}

void VisitStreamer::Send(Event item) {
  visit_->history.push_back(std::move(item));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    switch (visit_->history.back().kind) {
      case Event::Kind::kScan: ++stats_.scans_sent; break;
      case Event::Kind::kOdometry: ++stats_.odometry_sent; break;
      case Event::Kind::kImage: ++stats_.images_sent; break;
      default: break;
    }
  }
  if (visit_->writer && !Write(visit_->history.back())) StreamBroken();
}

bool VisitStreamer::Write(const Event& item) {
  if (item.kind == Event::Kind::kImage) {
    return visit_->writer->WriteImage(item.image_id, item.image, options_.image_chunk_bytes);
  }
  return visit_->writer->Write(item.message);
}

void VisitStreamer::Connect() {
  v1::SessionStart start;
  start.set_robot_id(options_.robot_id);
  start.set_session_id(visit_->session_id);
  start.set_dictionary_version(options_.dictionary_version);
  VisitAnswer base;
  base.session_id = visit_->session_id;
  base.label = visit_->label;
  base.attempt = visit_->attempt;
  auto writer = client_->OpenSession(start, [this, base](const v1::SessionUpdate& u) {
    VisitAnswer a = base;
    if (u.has_progress()) {
      a.state = VisitAnswer::State::kProgress;
      a.categorization = u.progress();
      a.dictionary_version = u.progress().dictionary_version();
    } else if (!u.accepted_dictionary_version().empty()) {
      a.state = VisitAnswer::State::kAccepted;
      a.dictionary_version = u.accepted_dictionary_version();
    } else {
      return;  // the final answer: published by FinishVisit with its timing
    }
    Publish(std::move(a));
  });
  if (!writer.ok()) return Failed(writer.status());
  visit_->writer = std::move(*writer);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.state = visit_->ending ? "finishing" : "streaming";
  }
  for (const Event& item : visit_->history) {
    if (!Write(item)) return StreamBroken();
  }
}

void VisitStreamer::StreamBroken() {
  auto answer = visit_->writer->Finish();
  Failed(answer.ok() ? InternalError("the session ended before its end") : answer.status());
}

void VisitStreamer::Failed(const Status& status) {
  visit_->writer.reset();
  VisitAnswer a;
  a.state = VisitAnswer::State::kError;
  a.session_id = visit_->session_id;
  a.label = visit_->label;
  a.attempt = visit_->attempt;
  a.error = status.ToString();
  // Only a lost server is worth streaming the same visit again: anything else
  // (a refused scan, a missing dictionary) would be refused again.
  a.retrying = status.code() == StatusCode::kUnavailable &&
               visit_->attempt < std::max(1, options_.session_attempts);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.last_error = a.error;
    stats_.state = a.retrying ? "retrying" : "idle";
    if (a.retrying) ++stats_.retries;
  }
  if (!a.retrying) {
    // Closed before it is said: whoever hears the answer may start the next room.
    CloseVisit(/*failed=*/true);
    return Publish(std::move(a));
  }
  Publish(a);
  const double backoff =
      std::min(options_.max_backoff_s, options_.retry_backoff_s * visit_->attempt);
  ++visit_->attempt;
  visit_->retry_at = Clock::now() + Seconds(backoff);
}

void VisitStreamer::FinishVisit() {
  const auto end_at = Clock::now();
  auto answer = visit_->writer->Finish();
  if (!answer.ok()) return Failed(answer.status());
  VisitAnswer a;
  a.state = VisitAnswer::State::kFinal;
  a.session_id = visit_->session_id;
  a.label = visit_->label;
  a.attempt = visit_->attempt;
  a.dictionary_version = answer->dictionary_version();
  a.categorization = std::move(*answer);
  a.end_to_answer_ms = std::chrono::duration<double, std::milli>(Clock::now() - end_at).count();
  visit_->writer.reset();
  CloseVisit(/*failed=*/false);
  Publish(std::move(a));
}

void VisitStreamer::CloseVisit(bool failed) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++(failed ? stats_.rooms_failed : stats_.rooms_finished);
  stats_.state = "idle";
  // A visit that failed before ~end_room: its later messages are dropped as
  // if no room were open, until the next ~start_room. (An ended one is
  // closed for the callbacks already, and a next room may be open.)
  if (!visit_->ending) {
    room_open_ = false;
    stats_.room_open = false;
  }
  visit_.reset();
}

void VisitStreamer::Publish(VisitAnswer answer) {
  if (on_answer_) on_answer_(answer);
}

}  // namespace roomcat::ros_bridge
