#include "server/dictionary_handlers.h"

#include <deque>
#include <mutex>

#include "core/common/logging.h"
#include "server/status_mapping.h"

namespace roomcat::server {
namespace {

class ExportReactor : public grpc::ServerWriteReactor<v1::DictionaryChunk> {
 public:
  ExportReactor(DictionaryRegistry* registry, const v1::ExportDictionaryRequest& request,
                uint32_t default_chunk_bytes) {
    std::string version = request.version();
    if (version.empty()) version = registry->ActiveVersion();
    if (version.empty()) {
      Finish(grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                          "no version given and no dictionary is active"));
      return;
    }
    auto info = registry->store()->GetInfo(version);
    if (!info.ok()) {
      Finish(ToGrpcStatus(info.status()));
      return;
    }
    auto bytes = registry->store()->LoadSerialized(version);
    if (!bytes.ok()) {
      Finish(ToGrpcStatus(bytes.status()));
      return;
    }
    info_ = std::move(*info);
    bytes_ = std::move(*bytes);
    chunk_ = request.chunk_bytes() > 0 ? request.chunk_bytes() : default_chunk_bytes;
    NextWrite();
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      Finish(grpc::Status(grpc::StatusCode::CANCELLED, "export interrupted"));
      return;
    }
    if (offset_ >= bytes_.size()) {
      Finish(grpc::Status::OK);
      return;
    }
    NextWrite();
  }

  void OnDone() override { delete this; }

 private:
  void NextWrite() {
    message_.Clear();
    if (offset_ == 0) *message_.mutable_info() = info_;
    const std::size_t n = std::min<std::size_t>(chunk_, bytes_.size() - offset_);
    message_.set_offset(offset_);
    message_.set_data(bytes_.substr(offset_, n));
    offset_ += n;
    message_.set_last(offset_ >= bytes_.size());
    StartWrite(&message_);
  }

  v1::DictionaryInfo info_;
  std::string bytes_;
  std::size_t chunk_ = 1 << 20;
  std::size_t offset_ = 0;
  v1::DictionaryChunk message_;
};

class ImportReactor : public grpc::ServerReadReactor<v1::DictionaryChunk> {
 public:
  ImportReactor(DictionaryRegistry* registry, v1::DictionaryInfo* response, int64_t max_bytes)
      : registry_(registry), response_(response), max_bytes_(max_bytes) {
    StartRead(&chunk_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the client finished sending
      Complete();
      return;
    }
    if (const Status s = Accept(); !s.ok()) {
      // Nothing is stored before the last chunk; say so with every refusal.
      Finish(ToGrpcStatus(Status(s.code(), s.message() + ": import refused, nothing was stored")));
      return;
    }
    StartRead(&chunk_);
  }

  void OnDone() override { delete this; }

 private:
  Status Accept() {
    if (saw_last_) return InvalidArgumentError("chunk after the one marked last");
    if (chunks_ == 0) {
      if (!chunk_.has_info() || chunk_.info().content_sha256().empty()) {
        return InvalidArgumentError(
            "the first chunk must carry info with content_sha256 of the dictionary");
      }
      announced_ = chunk_.info();
    } else if (chunk_.has_info()) {
      return InvalidArgumentError("only the first chunk may carry info");
    }
    if (chunk_.offset() != bytes_.size()) {
      return InvalidArgumentError("chunk " + std::to_string(chunks_) + " has offset " +
                                  std::to_string(chunk_.offset()) + ", expected " +
                                  std::to_string(bytes_.size()));
    }
    if (static_cast<int64_t>(bytes_.size() + chunk_.data().size()) > max_bytes_) {
      return ResourceExhaustedError("dictionary exceeds max_dictionary_bytes (" +
                                    std::to_string(max_bytes_) + ")");
    }
    bytes_ += chunk_.data();
    saw_last_ = chunk_.last();
    ++chunks_;
    return Status::Ok();
  }

  void Complete() {
    if (chunks_ == 0) {
      Finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "no dictionary chunks received"));
      return;
    }
    if (!saw_last_) {
      Finish(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                          "stream ended before the chunk marked last: import incomplete, "
                          "nothing was stored"));
      return;
    }
    std::string origin = announced_.origin().empty() ? "import" : announced_.origin();
    if (origin.rfind("upstream:", 0) != 0) origin = "import";
    auto info = registry_->PutSerialized(
        bytes_, announced_.content_sha256(),
        {.parent_version = announced_.parent_version(), .origin = origin});
    if (!info.ok()) {
      Finish(ToGrpcStatus(info.status()));
      return;
    }
    *response_ = *info;
    Finish(grpc::Status::OK);
  }

  DictionaryRegistry* registry_;
  v1::DictionaryInfo* response_;
  const int64_t max_bytes_;
  v1::DictionaryChunk chunk_;
  v1::DictionaryInfo announced_;
  std::string bytes_;
  int chunks_ = 0;
  bool saw_last_ = false;
};

// Pushes registry events to one watcher. Events queue up while a write is
// in flight; the stream ends when the client cancels or the server stops.
class WatchReactor : public grpc::ServerWriteReactor<v1::DictionaryEvent> {
 public:
  WatchReactor(DictionaryRegistry* registry, const v1::WatchDictionariesRequest& request)
      : registry_(registry) {
    // Lock order: the registry's listener lock, then mutex_ (OnEvent runs
    // under the former), so mutex_ is not held across Subscribe. Until
    // Subscribe returns no other thread sees this reactor; after it, OnEvent
    // only queues until started_, so nothing is written or finished (and
    // OnDone cannot run) before subscription_ is set.
    if (request.send_current()) {
      if (auto active = registry->Active()) {
        v1::DictionaryEvent e;
        *e.mutable_info() = active->info;
        e.set_kind(v1::DictionaryEvent::CURRENT);
        pending_.push_back(std::move(e));
      }
    }
    subscription_ = registry->Subscribe([this](const v1::DictionaryEvent& e) { OnEvent(e); });
    std::lock_guard<std::mutex> lock(mutex_);
    started_ = true;
    MaybeWriteLocked();
  }

  void OnWriteDone(bool ok) override {
    std::lock_guard<std::mutex> lock(mutex_);
    writing_ = false;
    if (!ok) {
      FinishLocked(grpc::Status(grpc::StatusCode::CANCELLED, "watcher went away"));
      return;
    }
    pending_.pop_front();
    MaybeWriteLocked();
  }

  void OnCancel() override {
    std::lock_guard<std::mutex> lock(mutex_);
    FinishLocked(grpc::Status(grpc::StatusCode::CANCELLED, "watch cancelled"));
  }

  void OnDone() override {
    registry_->Unsubscribe(subscription_);
    delete this;
  }

 private:
  // Called by the registry with its listener lock held: only enqueue.
  void OnEvent(const v1::DictionaryEvent& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return;
    if (e.kind() == v1::DictionaryEvent::KIND_UNSPECIFIED) {  // server stopping
      ending_ = true;
      MaybeWriteLocked();  // finishes once the pending events are written
      return;
    }
    pending_.push_back(e);
    MaybeWriteLocked();
  }

  void MaybeWriteLocked() {
    if (!started_ || finished_ || writing_) return;
    if (pending_.empty()) {
      if (ending_) FinishLocked(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                             "roomcatd is shutting down"));
      return;
    }
    writing_ = true;
    StartWrite(&pending_.front());
  }

  void FinishLocked(const grpc::Status& status) {
    if (finished_) return;
    finished_ = true;
    Finish(status);
  }

  DictionaryRegistry* registry_;
  int subscription_ = 0;
  std::mutex mutex_;
  std::deque<v1::DictionaryEvent> pending_;  // guarded by mutex_; front is in flight
  bool started_ = false;                     // guarded by mutex_; the constructor is done
  bool writing_ = false;                     // guarded by mutex_
  bool ending_ = false;                      // guarded by mutex_
  bool finished_ = false;                    // guarded by mutex_
};

}  // namespace

grpc::ServerWriteReactor<v1::DictionaryChunk>* NewExportReactor(
    DictionaryRegistry* registry, const v1::ExportDictionaryRequest& request,
    uint32_t default_chunk_bytes) {
  return new ExportReactor(registry, request, default_chunk_bytes);
}

grpc::ServerReadReactor<v1::DictionaryChunk>* NewImportReactor(DictionaryRegistry* registry,
                                                               v1::DictionaryInfo* response,
                                                               int64_t max_bytes) {
  return new ImportReactor(registry, response, max_bytes);
}

grpc::ServerWriteReactor<v1::DictionaryEvent>* NewWatchReactor(
    DictionaryRegistry* registry, grpc::CallbackServerContext*,
    const v1::WatchDictionariesRequest& request) {
  return new WatchReactor(registry, request);
}

}  // namespace roomcat::server
