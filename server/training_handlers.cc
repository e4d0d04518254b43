#include "server/training_handlers.h"

#include <algorithm>
#include <deque>
#include <filesystem>
#include <map>

#include "core/categorize/model.h"
#include "core/common/clock.h"
#include "core/common/logging.h"
#include "core/sensor/sensor_proto.h"
#include "server/status_mapping.h"

namespace roomcat::server {
namespace {

// Collects one labelled session; stores it whole at the end, in one
// transaction (or not at all).
class UploadReactor : public grpc::ServerReadReactor<v1::SessionRequest> {
 public:
  UploadReactor(storage::TrainingStore* store, const v1::ServerOptions& options,
                v1::UploadSessionResponse* response, Caller caller,
                std::function<void()> on_stored)
      : store_(store),
        limits_(options.session_limits()),
        response_(response),
        caller_(std::move(caller)),
        on_stored_(std::move(on_stored)) {
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "the upload ended without an `end` message: nothing was stored"));
      return;
    }
    auto done = Accept();
    if (!done.ok()) {
      Finish(ToGrpcStatus(done.status()));
      return;
    }
    if (*done) {
      Finish(ToGrpcStatus(Store()));
      return;
    }
    StartRead(&request_);
  }

  void OnDone() override { delete this; }

 private:
  // true when `end` arrived.
  Result<bool> Accept() {
    const auto& r = request_;
    if (!started_ && r.msg_case() != v1::SessionRequest::kStart) {
      return FailedPreconditionError("the first message of an upload must be `start`");
    }
    bytes_ += static_cast<int64_t>(r.ByteSizeLong());
    if (bytes_ > limits_.max_session_bytes()) {
      return ResourceExhaustedError("upload exceeds session_limits.max_session_bytes");
    }
    switch (r.msg_case()) {
      case v1::SessionRequest::kStart: {
        if (started_) return InvalidArgumentError("a second `start` in one upload");
        if (r.start().category().empty()) {
          return InvalidArgumentError("an upload is for training: start.category must be set");
        }
        if (r.start().robot_id().empty()) return InvalidArgumentError("start.robot_id is empty");
        RC_RETURN_IF_ERROR(caller_.MaySpeakFor(r.start().robot_id(), "the upload"));
        auto c = CategorySet::Default().Find(r.start().category());
        if (!c.ok()) return InvalidArgumentError(c.status().message());
        *recorded_.mutable_start() = r.start();
        recorded_.mutable_start()->set_category(CategorySet::Default().name(*c));
        if (recorded_.start().session_id().empty()) {
          recorded_.mutable_start()->set_session_id(r.start().robot_id() + "-" +
                                                    std::to_string(NowUnixMs()));
        }
        started_ = true;
        return false;
      }
      case v1::SessionRequest::kScan:
        if (recorded_.scans_size() >= limits_.max_scans()) {
          return ResourceExhaustedError("upload exceeds session_limits.max_scans");
        }
        *recorded_.add_scans() = r.scan();
        return false;
      case v1::SessionRequest::kOdometry:
        *recorded_.add_odometry() = r.odometry();
        return false;
      case v1::SessionRequest::kImageChunk: {
        const auto& c = r.image_chunk();
        auto& img = images_[c.image_id()];
        if (c.offset() == 0 && img.second.empty()) img.first = c.metadata();
        if (c.offset() != img.second.size()) {
          return InvalidArgumentError("image " + c.image_id() + ": chunk at offset " +
                                      std::to_string(c.offset()) + ", expected " +
                                      std::to_string(img.second.size()));
        }
        img.second += c.data();
        if (static_cast<int64_t>(img.second.size()) > limits_.max_image_bytes()) {
          return ResourceExhaustedError("image " + c.image_id() + " exceeds max_image_bytes");
        }
        if (c.last()) {
          v1::Image image = img.first;
          if (image.has_raw()) image.mutable_raw()->set_data(img.second);
          else image.mutable_encoded()->set_data(img.second);
          *recorded_.add_images() = std::move(image);
          images_.erase(c.image_id());
          if (recorded_.images_size() > limits_.max_images()) {
            return ResourceExhaustedError("upload exceeds session_limits.max_images");
          }
        }
        return false;
      }
      case v1::SessionRequest::kEnd:
        if (!images_.empty()) {
          return InvalidArgumentError("upload ended with image " + images_.begin()->first +
                                      " incomplete");
        }
        return true;
      case v1::SessionRequest::MSG_NOT_SET:
        break;
    }
    return InvalidArgumentError("empty session message");
  }

  Status Store() {
    // The whole session must be valid before anything is stored.
    RC_ASSIGN_OR_RETURN(sensor::RoomSession session, sensor::FromProto(recorded_));
    RC_RETURN_IF_ERROR(sensor::ValidateRoomSession(session));
    if (recorded_.scans_size() == 0 && recorded_.images_size() == 0) {
      return InvalidArgumentError(
          "the upload has no scans and no images: nothing to learn from, nothing was stored");
    }
    v1::TrainingSessionInfo info;
    info.set_session_id(recorded_.start().session_id());
    info.set_robot_id(recorded_.start().robot_id());
    info.set_category(recorded_.start().category());
    info.set_flat_id(recorded_.start().flat_id());
    info.set_scans(recorded_.scans_size());
    info.set_images(recorded_.images_size());
    info.set_received_unix_ms(NowUnixMs());
    RC_RETURN_IF_ERROR(store_->PutSession(info, {}, recorded_.SerializeAsString()));
    if (on_stored_) on_stored_();
    Logger("server")->info("stored training session {} ({}, {} scans, {} images)",
                           info.session_id(), info.category(), info.scans(), info.images());
    *response_->mutable_session() = info;
    return Status::Ok();
  }

  storage::TrainingStore* store_;
  const v1::SessionLimits& limits_;
  v1::UploadSessionResponse* response_;
  const Caller caller_;
  const std::function<void()> on_stored_;  // e.g. wakes the follower's forwarding
  v1::SessionRequest request_;
  v1::RecordedSession recorded_;
  std::map<std::string, std::pair<v1::Image, std::string>> images_;
  int64_t bytes_ = 0;
  bool started_ = false;
};

}  // namespace

grpc::ServerReadReactor<v1::SessionRequest>* NewUploadReactor(storage::TrainingStore* store,
                                                              const v1::ServerOptions& options,
                                                              v1::UploadSessionResponse* response,
                                                              Caller caller,
                                                              std::function<void()> on_stored) {
  return new UploadReactor(store, options, response, std::move(caller), std::move(on_stored));
}

// Streams the progress of one retraining run to its caller.
class RetrainReactor : public grpc::ServerWriteReactor<v1::RetrainProgress> {
 public:
  RetrainReactor() = default;

  void Fail(const Status& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    FinishLocked(ToGrpcStatus(s));
  }

  // From the training thread.
  void Send(v1::RetrainProgress p, bool last, const Status& status = Status::Ok()) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return;
    if (!status.ok()) {
      FinishLocked(ToGrpcStatus(status));
      return;
    }
    // pending_[0] may be in flight; of the lines behind it only the newest
    // progress is worth sending. The final message always goes.
    if (!last && pending_.size() >= 2) {
      pending_.back() = std::move(p);
    } else {
      pending_.push_back(std::move(p));
    }
    last_queued_ = last;
    PumpLocked();
  }

  void OnWriteDone(bool ok) override {
    std::lock_guard<std::mutex> lock(mutex_);
    writing_ = false;
    if (!ok) {
      cancelled_ = true;
      FinishLocked(grpc::Status(grpc::StatusCode::CANCELLED, "caller went away"));
      return;
    }
    pending_.pop_front();
    PumpLocked();
  }

  void OnCancel() override {
    cancelled_ = true;  // the training run polls it and stops
    std::lock_guard<std::mutex> lock(mutex_);
    FinishLocked(grpc::Status(grpc::StatusCode::CANCELLED,
                              "retrain call cancelled: the run stops, no version is stored"));
  }

  // True once the caller cancelled or went away (from any thread).
  bool Cancelled() const { return cancelled_; }

  void OnDone() override {
    std::unique_lock<std::mutex> lock(mutex_);
    done_ = true;
    if (worker_finished_) {
      lock.unlock();
      delete this;
    }
  }

  // The training thread is done with this reactor.
  void WorkerFinished() {
    std::unique_lock<std::mutex> lock(mutex_);
    worker_finished_ = true;
    if (done_) {
      lock.unlock();
      delete this;
    }
  }

 private:
  void PumpLocked() {
    if (finished_ || writing_) return;
    if (pending_.empty()) {
      if (last_queued_) FinishLocked(grpc::Status::OK);
      return;
    }
    writing_ = true;
    StartWrite(&pending_.front());
  }
  void FinishLocked(const grpc::Status& s) {
    if (finished_) return;
    finished_ = true;
    Finish(s);
  }

  std::atomic<bool> cancelled_{false};
  std::mutex mutex_;
  std::deque<v1::RetrainProgress> pending_;  // front in flight while writing_
  bool writing_ = false;
  bool last_queued_ = false;
  bool finished_ = false;
  bool done_ = false;
  bool worker_finished_ = false;
};

grpc::ServerWriteReactor<v1::RetrainProgress>* Retrainer::NewReactor(
    const v1::RetrainRequest& request) {
  auto* reactor = new RetrainReactor();
  std::lock_guard<std::mutex> lock(mutex_);
  if (shut_down_) {
    reactor->Fail(UnavailableError("roomcatd is shutting down"));
    reactor->WorkerFinished();
    return reactor;
  }
  if (running_) {
    reactor->Fail(AbortedError("a retraining is already running; wait for it (one at a time)"));
    reactor->WorkerFinished();
    return reactor;
  }
  running_ = true;
  if (worker_.joinable()) worker_.join();  // the previous, finished run
  worker_ = std::thread([this, reactor, request] {
    auto progress = [reactor](std::string stage, double f, std::string msg = {}) {
      v1::RetrainProgress p;
      p.set_stage(std::move(stage));
      p.set_fraction(f);
      p.set_message(std::move(msg));
      reactor->Send(std::move(p), false);
    };
    // The caller cancelling or the server shutting down stops the run.
    auto cancelled = [this, reactor] { return stopping_.load() || reactor->Cancelled(); };
    auto run = [&]() -> Result<v1::RetrainProgress> {
      progress("load", 0.0, "reading stored training sessions");
      RC_ASSIGN_OR_RETURN(auto blobs, store_->LoadRecordedSessions());
      if (blobs.empty()) {
        return FailedPreconditionError("no training sessions are stored: upload some first");
      }
      std::vector<sensor::RoomSession> sessions;
      std::vector<categorize::TrainingRoom> rooms;
      const CategorySet& categories = CategorySet::Default();
      for (const std::string& name : request.categories()) {
        if (auto c = categories.Find(name); !c.ok()) {
          return InvalidArgumentError("retrain: " + c.status().message());
        }
      }
      sessions.reserve(blobs.size());
      // Session ids are unique per robot: the trainer (and the dictionary's
      // list of what it learned) sees "robot/session". Dictionaries trained
      // before that list bare ids, unique then; both count as learned.
      std::vector<std::string> bare_ids;
      for (const std::string& b : blobs) {
        v1::RecordedSession r;
        if (!r.ParseFromString(b)) return DataLossError("a stored training session is corrupt");
        RC_ASSIGN_OR_RETURN(sensor::RoomSession s, sensor::FromProto(r));
        bare_ids.push_back(s.session_id);
        s.session_id = s.robot_id + "/" + s.session_id;
        sessions.push_back(std::move(s));
      }
      for (const auto& s : sessions) {
        RC_ASSIGN_OR_RETURN(CategoryId c, categories.Find(s.category.value_or("")));
        if (!request.categories().empty() &&
            std::find(request.categories().begin(), request.categories().end(),
                      categories.name(c)) == request.categories().end()) {
          continue;
        }
        rooms.push_back({&s, c});
      }
      // Incremental (the default): learn the sessions the active dictionary
      // has not seen on top of it. From scratch: relearn everything stored.
      const std::shared_ptr<const LoadedDictionary> active = registry_->Active();
      const bool incremental = !request.from_scratch() && active != nullptr;
      const categorize::RoomModel* current = incremental ? &active->runtime->model() : nullptr;
      if (current != nullptr && !(current->categories == categories)) {
        return FailedPreconditionError("the active dictionary " + active->info.version() +
                                       " has other categories than this server: retrain "
                                       "from scratch");
      }
      if (current != nullptr) {
        const auto& seen = current->training_sessions;
        std::erase_if(rooms, [&](const categorize::TrainingRoom& r) {
          const std::string& bare = bare_ids[static_cast<std::size_t>(r.session - sessions.data())];
          return std::binary_search(seen.begin(), seen.end(), r.session->session_id) ||
                 std::binary_search(seen.begin(), seen.end(), bare);
        });
        if (rooms.empty()) {
          return FailedPreconditionError(
              "no stored training session is new to the active dictionary " +
              active->info.version() + (request.categories().empty() ? "" : " in these categories") +
              ": upload new labelled sessions, or retrain from scratch to relearn the stored ones");
        }
      }
      if (rooms.empty()) {
        return FailedPreconditionError("no stored training session is in the requested categories");
      }
      auto report_progress = [&](std::string_view stage, double f) {
        // The trainer's own "done" is not the run's end: "store" follows.
        if (stage == "done") return;
        progress(std::string(stage), 0.05 + 0.9 * f);
      };
      categorize::TrainingReport report;
      categorize::TrainerOptions options = options_;
      if (current == nullptr && active != nullptr && !features_configured_) {
        // From scratch: describe images as the active version did, when it
        // used the configured CNN (its input size, means, layer, pooling).
        const auto& recorded = active->runtime->model().feature_config;
        auto& dnn = options.runtime.features.dnn;
        if (recorded && !dnn.model_path.empty() &&
            std::filesystem::path(recorded->model_path).filename() ==
                std::filesystem::path(dnn.model_path).filename()) {
          dnn = categorize::RecordedWithLocalFiles(*recorded, dnn);
        }
      }
      RC_ASSIGN_OR_RETURN(
          categorize::RoomModel model,
          current != nullptr
              ? categorize::UpdateModel(*current, rooms, options, compute_, report_progress,
                                        &report, cancelled)
              : categorize::TrainModel(rooms, categories, options, compute_, report_progress,
                                       &report, cancelled));
      // Cancelled after the last check: still store nothing.
      if (cancelled()) return CancelledError("training cancelled");
      // The parent is the version learned on (incremental) or replaced.
      const std::string parent = active ? active->info.version() : std::string();
      RC_ASSIGN_OR_RETURN(auto info, registry_->Put(categorize::ModelToProto(model),
                                                    {.parent_version = parent,
                                                     .origin = "retrain"}));
      if (request.activate()) RC_RETURN_IF_ERROR(registry_->Activate(info.version()).status());
      v1::RetrainProgress last;
      last.set_stage("store");
      last.set_fraction(1.0);
      last.set_new_version(info.version());
      last.set_message(
          (incremental ? "incremental on " + active->info.version() + ": trained on " +
                             std::to_string(rooms.size()) + " new sessions"
                       : "trained on " + std::to_string(rooms.size()) + " sessions") +
          " (" + std::to_string(report.laser_exemplars) + " laser, " +
          std::to_string(report.vision_exemplars) + " vision exemplars)" +
          (request.activate() ? "; active" : ""));
      return last;
    };
    auto result = run();
    if (!result.ok()) Logger("server")->warn("retrain failed: {}", result.status().ToString());
    {
      // Free the retrainer before the caller hears the outcome, so a call it
      // makes next is not refused as "already running". A new run joins
      // this thread, which only has the two lines below left.
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = false;
    }
    if (result.ok()) {
      reactor->Send(std::move(*result), true);
    } else {
      reactor->Send({}, true, result.status());
    }
    reactor->WorkerFinished();
  });
  return reactor;
}

void Retrainer::Shutdown() {
  std::thread worker;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    shut_down_ = true;
    stopping_ = true;  // a run in progress stops at its next check
    worker = std::move(worker_);
  }
  if (worker.joinable()) worker.join();
}

}  // namespace roomcat::server
