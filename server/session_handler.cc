#include "server/session_handler.h"

#include <chrono>
#include <cmath>
#include <deque>
#include <mutex>
#include <optional>

#include "core/common/logging.h"
#include "core/laser/pipeline.h"
#include "core/sensor/sensor_proto.h"
#include "server/status_mapping.h"

namespace roomcat::server {
namespace {

using Clock = std::chrono::steady_clock;

void FillDistribution(const categorize::Distribution& d, const std::string& reason,
                      const CategorySet& categories, v1::CategoryDistribution* out) {
  out->set_available(d.available);
  if (!d.available) out->set_reason(reason.empty() ? "no data" : reason);
  for (int c = 0; c < d.size(); ++c) {
    auto* p = out->add_probabilities();
    p->set_category(categories.name(c));
    p->set_probability(d.p[c]);
  }
  if (d.available && d.Map() >= 0) out->set_map_category(categories.name(d.Map()));
}

// An image being received in chunks.
struct PendingImage {
  v1::Image metadata;
  std::string bytes;
  uint64_t announced = 0;
};

class SessionReactor : public grpc::ServerBidiReactor<v1::SessionRequest, v1::SessionUpdate> {
 public:
  SessionReactor(DictionaryRegistry* registry, FairQueue* compute, SessionAdmission* admission,
                 const v1::ServerOptions& options, Caller caller,
                 std::atomic<int>* active_sessions)
      : registry_(registry),
        compute_(compute),
        limits_(options.session_limits()),
        caller_(std::move(caller)),
        admission_(admission),
        active_sessions_(active_sessions) {
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the client half-closed (normal after `end`) or went away
      std::lock_guard<std::mutex> lock(mutex_);
      half_closed_ = true;
      if (!dictionary_) {
        FinishLocked(ToGrpcStatus(FailedPreconditionError(
            "the session stream ended without a `start`: the first message of a session "
            "must be `start`")));
      } else if (!ended_) {
        FinishLocked(ToGrpcStatus(
            InvalidArgumentError("the session stream ended without an `end` message")));
      } else {
        PumpLocked();  // the final answer may be out already: finish OK now
      }
      return;
    }
    const Status s = Handle(request_);
    if (!s.ok()) {
      Fail(s);
      return;
    }
    // Keep reading after `end` too, so a stray message is refused, not ignored.
    std::lock_guard<std::mutex> lock(mutex_);
    if (!finished_) StartRead(&request_);
  }

  void OnWriteDone(bool ok) override {
    std::lock_guard<std::mutex> lock(mutex_);
    writing_ = false;
    if (!ok) {
      FinishLocked(grpc::Status(grpc::StatusCode::CANCELLED, "client stopped reading"));
      return;
    }
    outbox_.pop_front();
    PumpLocked();
  }

  void OnCancel() override {
    std::lock_guard<std::mutex> lock(mutex_);
    cancelled_ = true;
    FinishLocked(grpc::Status(grpc::StatusCode::CANCELLED, "session cancelled"));
  }

  void OnDone() override {
    // Compute tasks hold a shared_ptr to the state they need, never `this`
    // after done; wait for them so their writes cannot race deletion.
    std::unique_lock<std::mutex> lock(mutex_);
    tasks_idle_.wait(lock, [this] { return outstanding_ == 0; });
    ReleaseSlotLocked();
    lock.unlock();
    delete this;
  }

 private:
  Status Handle(const v1::SessionRequest& r) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (ended_) return InvalidArgumentError("message after the session's `end`");
    if (r.msg_case() != v1::SessionRequest::kStart && !dictionary_) {
      return FailedPreconditionError("the first message of a session must be `start`");
    }
    switch (r.msg_case()) {
      case v1::SessionRequest::kStart:
        return OnStartLocked(r.start());
      case v1::SessionRequest::kScan:
        return OnScanLocked(r.scan());
      case v1::SessionRequest::kOdometry:
        return OnOdometryLocked(r.odometry());
      case v1::SessionRequest::kImageChunk:
        return OnImageChunkLocked(r.image_chunk());
      case v1::SessionRequest::kEnd:
        return OnEndLocked();
      case v1::SessionRequest::MSG_NOT_SET:
        return InvalidArgumentError("empty session message (no start/scan/odometry/image/end)");
    }
    return InvalidArgumentError("unknown session message");
  }

  Status OnStartLocked(const v1::SessionStart& start) {
    if (dictionary_) return InvalidArgumentError("a second `start` in one session");
    if (start.robot_id().empty()) return InvalidArgumentError("start.robot_id is empty");
    RC_RETURN_IF_ERROR(caller_.MaySpeakFor(start.robot_id(), "the session"));
    auto active = registry_->Active();
    if (!start.dictionary_version().empty() &&
        (!active || start.dictionary_version() != active->info.version())) {
      // Pinned to another version: say whether it exists at all.
      const std::string active_version = active ? active->info.version() : "none";
      if (auto info = registry_->store()->GetInfo(start.dictionary_version()); !info.ok()) {
        if (info.status().code() != StatusCode::kNotFound) return info.status();
        return NotFoundError("dictionary " + start.dictionary_version() +
                             " does not exist (the active one is " + active_version + ")");
      }
      return FailedPreconditionError("dictionary " + start.dictionary_version() +
                                     " is not the active one (" + active_version +
                                     "); activate it first");
    }
    if (!active) {
      return FailedPreconditionError("no dictionary is active: train or import one and activate it");
    }
    dictionary_ = active;
    votes_.emplace(dictionary_->runtime->num_categories());
    session_.robot_id = start.robot_id();
    session_.session_id = start.session_id().empty()
                              ? start.robot_id() + "-" +
                                    std::to_string(Clock::now().time_since_epoch().count())
                              : start.session_id();
    session_.flat_id = start.flat_id();
    cutter_.emplace(dictionary_->runtime->options().pipeline);
    laser_on_ = dictionary_->runtime->model().has_laser();
    Logger("server")->info("session {} of robot {} started on dictionary {}",
                           session_.session_id, session_.robot_id, dictionary_->info.version());
    v1::SessionUpdate u;
    u.set_session_id(session_.session_id);
    u.set_accepted_dictionary_version(dictionary_->info.version());
    QueueLocked(std::move(u));
    return Status::Ok();
  }

  Status OnScanLocked(const v1::LaserScan& proto) {
    if (static_cast<int>(session_.scans.size()) >= limits_.max_scans()) {
      return ResourceExhaustedError("session exceeds session_limits.max_scans (" +
                                    std::to_string(limits_.max_scans()) + ")");
    }
    auto scan = sensor::FromProto(proto);
    const std::string where = "scan " + std::to_string(session_.scans.size());
    if (!scan.ok()) return scan.status().WithContext(where);
    RC_RETURN_IF_ERROR(sensor::ValidateLaserScan(*scan).WithContext(where));
    if (!session_.scans.empty() && scan->stamp < session_.scans.back().stamp) {
      return InvalidArgumentError(where + ": stamp " + std::to_string(scan->stamp) +
                                  " is before the previous scan's " +
                                  std::to_string(session_.scans.back().stamp));
    }
    RC_RETURN_IF_ERROR(AddBytesLocked(proto.ranges_size() * 8ll));
    const double stamp = scan->stamp;
    session_.scans.push_back(std::move(*scan));
    // The tours this scan completes, cut as offline (laser::TourCutter).
    for (const laser::TourRange& t : cutter_->Add(stamp)) {
      if (laser_on_) RC_RETURN_IF_ERROR(ScheduleTourLocked(t.first, t.count));
    }
    return Status::Ok();
  }

  Status OnOdometryLocked(const v1::Odometry& proto) {
    auto odom = sensor::FromProto(proto);
    const std::string where = "odometry " + std::to_string(session_.odometry.size());
    if (!odom.ok()) return odom.status().WithContext(where);
    RC_RETURN_IF_ERROR(sensor::ValidateOdometry(*odom).WithContext(where));
    if (!session_.odometry.empty() && odom->stamp < session_.odometry.back().stamp) {
      return InvalidArgumentError(where + ": stamp " + std::to_string(odom->stamp) +
                                  " is before the previous odometry's " +
                                  std::to_string(session_.odometry.back().stamp));
    }
    RC_RETURN_IF_ERROR(AddBytesLocked(64));
    session_.odometry.push_back(std::move(*odom));
    return Status::Ok();
  }

  Status OnImageChunkLocked(const v1::ImageChunk& chunk) {
    if (chunk.image_id().empty()) return InvalidArgumentError("image chunk without image_id");
    auto it = images_.find(chunk.image_id());
    if (it == images_.end()) {
      if (images_received_ >= limits_.max_images()) {
        return ResourceExhaustedError("session exceeds session_limits.max_images (" +
                                      std::to_string(limits_.max_images()) + ")");
      }
      if (chunk.offset() != 0) {
        return InvalidArgumentError("image " + chunk.image_id() +
                                    ": first chunk must start at offset 0");
      }
      if (static_cast<int64_t>(chunk.total_bytes()) > limits_.max_image_bytes()) {
        return ResourceExhaustedError("image " + chunk.image_id() + " of " +
                                      std::to_string(chunk.total_bytes()) +
                                      " bytes exceeds session_limits.max_image_bytes (" +
                                      std::to_string(limits_.max_image_bytes()) + ")");
      }
      it = images_.emplace(chunk.image_id(), PendingImage{}).first;
      it->second.metadata = chunk.metadata();
      it->second.announced = chunk.total_bytes();
      ++images_received_;
    }
    PendingImage& img = it->second;
    if (chunk.offset() != img.bytes.size()) {
      return InvalidArgumentError("image " + chunk.image_id() + ": chunk at offset " +
                                  std::to_string(chunk.offset()) + ", expected " +
                                  std::to_string(img.bytes.size()));
    }
    if (static_cast<int64_t>(img.bytes.size() + chunk.data().size()) > limits_.max_image_bytes()) {
      return ResourceExhaustedError("image " + chunk.image_id() +
                                    " exceeds session_limits.max_image_bytes");
    }
    RC_RETURN_IF_ERROR(AddBytesLocked(static_cast<int64_t>(chunk.data().size())));
    img.bytes += chunk.data();
    if (!chunk.last()) return Status::Ok();
    if (img.announced != 0 && img.announced != img.bytes.size()) {
      return InvalidArgumentError("image " + chunk.image_id() + ": announced " +
                                  std::to_string(img.announced) + " bytes, received " +
                                  std::to_string(img.bytes.size()));
    }
    v1::Image proto = std::move(img.metadata);
    if (proto.has_raw()) {
      proto.mutable_raw()->set_data(std::move(img.bytes));
    } else {
      proto.mutable_encoded()->set_data(std::move(img.bytes));
    }
    const std::string id = chunk.image_id();
    images_.erase(it);
    auto image = sensor::FromProto(proto);
    if (!image.ok()) return image.status().WithContext("image " + id);
    RC_RETURN_IF_ERROR(sensor::ValidateImage(*image).WithContext("image " + id));
    return ScheduleImageLocked(id, std::move(*image));
  }

  Status OnEndLocked() {
    if (!images_.empty()) {
      return InvalidArgumentError("session ended with image " + images_.begin()->first +
                                  " incomplete (no chunk marked last)");
    }
    for (const laser::TourRange& t : cutter_->Finish()) {
      if (laser_on_) RC_RETURN_IF_ERROR(ScheduleTourLocked(t.first, t.count));
    }
    if (laser_on_ && session_.scans.empty()) WarnLocked("no scans");
    ended_ = true;
    end_time_ = Clock::now();
    MaybeFinalLocked();
    return Status::Ok();
  }

  Status AddBytesLocked(int64_t bytes) {
    bytes_ += bytes;
    if (bytes_ > limits_.max_session_bytes()) {
      return ResourceExhaustedError("session exceeds session_limits.max_session_bytes (" +
                                    std::to_string(limits_.max_session_bytes()) + ")");
    }
    return Status::Ok();
  }

  // Copies what the tour needs, so the task never touches the reactor's
  // growing session.
  Status ScheduleTourLocked(int first, int count) {
    auto snapshot = std::make_shared<sensor::RoomSession>();
    snapshot->session_id = session_.session_id;
    snapshot->scans.assign(session_.scans.begin() + first,
                           session_.scans.begin() + first + count);
    snapshot->odometry = session_.odometry;
    auto runtime = dictionary_->runtime;
    return SubmitLocked([this, snapshot, runtime, first]() -> Result<Outcome> {
      const auto odometry = laser::OdometryAtScans(*snapshot);
      auto tour = laser::BuildTourLmvg(*snapshot, odometry, 0,
                                       static_cast<int>(snapshot->scans.size()),
                                       runtime->model().vocabulary, runtime->options().pipeline);
      if (!tour.ok()) return tour.status();
      tour->first_scan = first;
      // A tour too poor for an LMVG casts no vote (as offline), but says why.
      const std::string reason = laser::NoLmvgReason(*tour, runtime->options().pipeline);
      if (!reason.empty()) return Outcome{std::nullopt, laser::DescribeMiss(*tour, reason)};
      RC_ASSIGN_OR_RETURN(auto d, runtime->LaserVote(tour->graph));
      return Outcome{std::move(d), ""};
    }, /*laser=*/true);
  }

  Status ScheduleImageLocked(const std::string& id, sensor::Image image) {
    auto runtime = dictionary_->runtime;
    auto img = std::make_shared<sensor::Image>(std::move(image));
    return SubmitLocked([runtime, img, id]() -> Result<Outcome> {
      auto d = runtime->VisionVote(*img);
      if (!d.ok()) return d.status().WithContext("image " + id);
      return Outcome{std::move(*d), ""};
    }, /*laser=*/false);
  }

  // A task's result: a vote, or none and why (`miss`, laser tours only).
  struct Outcome {
    std::optional<categorize::Distribution> vote;
    std::string miss;
  };
  using Work = std::function<Result<Outcome>()>;

  Status SubmitLocked(Work work, bool laser) {
    ++outstanding_;
    // Queued per robot: threads take the robots' tasks in turn (fair share).
    const Status s = compute_->Submit(session_.robot_id, [this, work = std::move(work), laser] {
      // A cancelled, expired or failed session's queued work is skipped.
      const auto started = Clock::now();
      Result<Outcome> r = cancelled_flag()
                              ? Result<Outcome>(CancelledError("session cancelled"))
                              : work();
      std::lock_guard<std::mutex> lock(mutex_);
      compute_s_ += std::chrono::duration<double>(Clock::now() - started).count();
      if (!r.ok()) {
        FinishLocked(ToGrpcStatus(r.status()));
      } else if (r->vote.has_value()) {
        if (laser) votes_->AddLaser(*r->vote); else votes_->AddVision(*r->vote);
        QueueProgressLocked(/*final=*/false);
      } else if (!r->miss.empty()) {
        // Warned at once, not only in the final answer (issue 25).
        WarnLocked(r->miss);
      }
      --outstanding_;
      MaybeFinalLocked();
      if (outstanding_ == 0) tasks_idle_.notify_all();
    });
    if (!s.ok()) {
      --outstanding_;
      return s.code() == StatusCode::kResourceExhausted
                 ? ResourceExhaustedError("roomcatd is at capacity (compute queue full): retry later")
                 : s;
    }
    return Status::Ok();
  }

  bool cancelled_flag() {
    std::lock_guard<std::mutex> lock(mutex_);
    return cancelled_ || finished_;
  }

  void WarnLocked(std::string warning) {
    Logger("server")->warn("session {}: {}", session_.session_id, warning);
    if (warning.rfind("tour @", 0) == 0 || warning == "no scans") {
      votes_->AddLaserMiss(warning);
    }
    warnings_.push_back(std::move(warning));
    QueueProgressLocked(/*final=*/false, warnings_.back());
  }

  // A progress message carries `warning`, the new one, if any; the final
  // answer every warning of the session.
  void QueueProgressLocked(bool final, const std::string& warning = "") {
    if (finished_) return;
    auto answer = votes_->Answer(*dictionary_->runtime);
    if (!answer.ok()) {
      FinishLocked(ToGrpcStatus(answer.status()));
      return;
    }
    v1::SessionUpdate u;
    u.set_session_id(session_.session_id);
    v1::Categorization* c = final ? u.mutable_final() : u.mutable_progress();
    FillCategorization(*answer, dictionary_->runtime->model().categories,
                       dictionary_->runtime->fusion_weight(), c);
    c->set_dictionary_version(dictionary_->info.version());
    if (final) {
      for (const std::string& w : warnings_) c->add_warnings(w);
    } else if (!warning.empty()) {
      c->add_warnings(warning);
    }
    if (final) {
      c->set_latency_ms(std::chrono::duration<double, std::milli>(Clock::now() - end_time_).count());
      Logger("server")->info("session {}: {} ({} LMVGs, {} images, {:.0f} ms after end)",
                             session_.session_id, c->fused().map_category(), c->lmvgs(),
                             c->images(), c->latency_ms());
    }
    QueueLocked(std::move(u));
  }

  void MaybeFinalLocked() {
    if (!ended_ || outstanding_ > 0 || final_sent_ || finished_) return;
    final_sent_ = true;
    QueueProgressLocked(/*final=*/true);
    PumpLocked();
  }

  void QueueLocked(v1::SessionUpdate u) {
    outbox_.push_back(std::move(u));
    PumpLocked();
  }

  void PumpLocked() {
    if (finished_ || writing_) return;
    if (outbox_.empty()) {
      // OK only once the client has half-closed too: until then a message
      // after `end` can still arrive, and it is refused, whatever the timing.
      if (final_sent_ && half_closed_) FinishLocked(grpc::Status::OK);
      return;
    }
    writing_ = true;
    StartWrite(&outbox_.front());
  }

  void Fail(const Status& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    Logger("server")->warn("session {}: {}", session_.session_id.empty() ? "?" : session_.session_id,
                           s.ToString());
    FinishLocked(ToGrpcStatus(s));
  }

  void FinishLocked(const grpc::Status& status) {
    if (finished_) return;
    finished_ = true;
    // The slot is free as soon as the client can see the end: a client that
    // opens its next session at once must not find this one still counted.
    // Tasks still queued for it are skipped when they reach a thread.
    ReleaseSlotLocked();
    Finish(status);
  }

  void ReleaseSlotLocked() {
    if (slot_released_) return;
    slot_released_ = true;
    active_sessions_->fetch_sub(1);
    if (admission_ != nullptr) admission_->Done(final_sent_, compute_s_);
  }

  DictionaryRegistry* registry_;
  FairQueue* compute_;
  const v1::SessionLimits& limits_;  // lives in the server's options
  const Caller caller_;
  SessionAdmission* const admission_;        // admitted by NewSessionReactor (may be null)
  std::atomic<int>* const active_sessions_;  // counted in by NewSessionReactor
  bool slot_released_ = false;               // guarded by mutex_
  double compute_s_ = 0;                     // task time spent on this session
  v1::SessionRequest request_;  // the read in flight

  std::mutex mutex_;  // guards everything below
  std::condition_variable tasks_idle_;
  std::shared_ptr<const LoadedDictionary> dictionary_;  // pinned for the whole session
  std::optional<categorize::SessionVotes> votes_;
  sensor::RoomSession session_;
  std::map<std::string, PendingImage> images_;
  int images_received_ = 0;
  std::optional<laser::TourCutter> cutter_;  // set at `start`
  std::vector<std::string> warnings_;         // every warning so far
  bool laser_on_ = false;
  int64_t bytes_ = 0;
  int outstanding_ = 0;
  bool ended_ = false;
  bool final_sent_ = false;
  bool half_closed_ = false;  // the client's reads are done
  bool writing_ = false;
  bool finished_ = false;
  bool cancelled_ = false;
  Clock::time_point end_time_;
  std::deque<v1::SessionUpdate> outbox_;  // front is in flight while writing_
};

}  // namespace

void FillCategorization(const categorize::RoomAnswer& answer, const CategorySet& categories,
                        double laser_weight, v1::Categorization* out) {
  FillDistribution(answer.laser, answer.laser_reason, categories, out->mutable_laser());
  FillDistribution(answer.vision, answer.vision_reason, categories, out->mutable_vision());
  FillDistribution(answer.fused, answer.fused_reason, categories, out->mutable_fused());
  out->set_lmvgs(answer.lmvgs);
  out->set_images(answer.images);
  out->set_laser_weight(laser_weight);
}

grpc::ServerBidiReactor<v1::SessionRequest, v1::SessionUpdate>* NewSessionReactor(
    grpc::CallbackServerContext* ctx, DictionaryRegistry* registry, FairQueue* compute,
    SessionAdmission* admission, const v1::ServerOptions& options, Caller caller,
    std::atomic<int>* active_sessions) {
  const int limit = options.session_limits().max_active_sessions();
  // Count in first, then check, so two racing calls cannot both take the
  // last slot.
  if (active_sessions->fetch_add(1) >= limit) {
    active_sessions->fetch_sub(1);
    return new RejectedBidiReactor<v1::SessionRequest, v1::SessionUpdate>(
        grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                     "roomcatd has " + std::to_string(limit) +
                         " open sessions (session_limits.max_active_sessions): retry later"));
  }
  if (admission != nullptr) {
    const auto deadline = ctx->deadline();
    const double remaining_s =
        deadline == std::chrono::system_clock::time_point::max()
            ? INFINITY
            : std::chrono::duration<double>(deadline - std::chrono::system_clock::now()).count();
    if (Status s = admission->Admit(remaining_s); !s.ok()) {
      active_sessions->fetch_sub(1);
      return new RejectedBidiReactor<v1::SessionRequest, v1::SessionUpdate>(ToGrpcStatus(s));
    }
  }
  return new SessionReactor(registry, compute, admission, options, std::move(caller),
                            active_sessions);
}

}  // namespace roomcat::server
