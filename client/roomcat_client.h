#ifndef ROOMCAT_CLIENT_ROOMCAT_CLIENT_H_
#define ROOMCAT_CLIENT_ROOMCAT_CLIENT_H_

// The reusable roomcat client library: a thin, deadline-carrying wrapper
// around the RoomCategorizer stub and gRPC health. Uses proto only.

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "core/common/status.h"
#include "grpc_health/v1/health.grpc.pb.h"
#include "roomcat/v1/service.grpc.pb.h"

namespace roomcat::client {

struct ClientOptions {
  std::string address = "127.0.0.1:50051";  // host:port of roomcatd
  double deadline_s = 10.0;                 // per call (> 0)
  // The long calls' deadline (StreamSession, Categorize, UploadSession,
  // Retrain, ExportDictionary, ImportDictionary), whose work grows with the
  // room or the store: < 0 the same as deadline_s, 0 none (the roomcat CLI's
  // default unless --deadline is given; Ctrl-C still stops it).
  double long_call_deadline_s = -1;
  std::string token;                        // bearer token, if the server wants one
  std::string tls_ca_path;                  // PEM CA: use TLS when set
  // Bounds on gRPC's own reconnection backoff (0 = gRPC's defaults, which
  // grow to 120 s): a long-lived client such as a follower sets them so it
  // notices a restarted server soon.
  int initial_reconnect_backoff_ms = 0;
  int max_reconnect_backoff_ms = 0;
  // StreamSession: attempts in all when a session fails with UNAVAILABLE
  // (the server went away, e.g. a killed replica). Streaming a recorded room
  // again is safe (categorizing stores nothing), and with several servers
  // behind the address (a DNS name of replicas, or "ipv4:H1:P1,H2:P2") the
  // retry goes to one that is up. 1 = no retry.
  int session_attempts = 1;
};

struct HealthReport {
  // grpc.health.v1 status of the server ("") and of the categorizer service
  // (SERVING once a dictionary is active).
  grpc::health::v1::HealthCheckResponse::ServingStatus server;
  grpc::health::v1::HealthCheckResponse::ServingStatus categorizer;
  v1::ServerInfo info;
  // Why `info` is empty, when the server refused GetServerInfo (a server
  // with robot tokens and a call without one: health itself needs none).
  std::string info_error;
};

// A session's messages and when each is due, in seconds after `start` is
// sent (burst: all 0). Computed as data, so the pacing can be tested
// without a clock.
struct SessionSchedule {
  std::vector<v1::SessionRequest> messages;
  std::vector<double> due_s;  // same length as messages, non-decreasing
};

// The messages as StreamSession sends them, all due at once: start, scans
// and odometry merged by stamp, images in chunks, end.
SessionSchedule BurstSchedule(const v1::RecordedSession& session,
                              uint32_t image_chunk_bytes = 64 << 10);

// A robot in real time: start at 0; each scan and odometry at its stamp
// minus the session's first sensor stamp; image k (all its chunks) at
// k * image_every_s; merged by due time (sensor messages first at a tie);
// `end` at the later of the last sensor stamp and the last image. So with
// more images than fit in the recorded visit at that rate, the robot stays
// until its last photo.
SessionSchedule RealtimeSchedule(const v1::RecordedSession& session, double image_every_s,
                                 uint32_t image_chunk_bytes = 64 << 10);

// What a scheduled session measured, from the client's side.
struct ScheduledAnswer {
  v1::Categorization final;
  double end_to_answer_s = 0;  // `end` handed to gRPC → final answer read
  double end_sent_s = 0;       // `end` sent, seconds after `start`
  double max_send_lag_s = 0;   // how far the client fell behind the schedule
  int progress_updates = 0;    // progressive answers before the final
};

class RoomcatClient;

// A Session stream written message by message, for a robot that streams a
// room as it drives (the ROS bridge, client/ros/): RoomcatClient::OpenSession
// sends `start`, each Write one message (one write in flight: it blocks
// until gRPC takes the message), Finish sends `end`, half-closes and returns
// the final answer. One writer thread; `on_update` runs on the stream's
// reader thread. The client that opened it must outlive it.
class SessionWriter {
 public:
  ~SessionWriter();  // cancels a stream that was not finished
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  // False once the stream has ended (the server refused a message or went
  // away): Finish says why.
  bool Write(const v1::SessionRequest& message);
  // An image in chunks under `image_id` (unique within the session).
  bool WriteImage(const std::string& image_id, const v1::Image& image,
                  uint32_t image_chunk_bytes = 64 << 10);
  // `end`, the half-close, then the final answer or why there is none
  // ("cannot reach roomcatd at ..." UNAVAILABLE when the server went away).
  Result<v1::Categorization> Finish();
  // Ends the stream from any thread; Finish then returns CANCELLED.
  void Cancel();

 private:
  friend class RoomcatClient;
  struct Impl;
  explicit SessionWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class RoomcatClient {
 public:
  static Result<std::unique_ptr<RoomcatClient>> Connect(const ClientOptions& options);
  // For tests: a client over an existing channel (e.g. in-process).
  RoomcatClient(std::shared_ptr<grpc::Channel> channel, ClientOptions options);

  Result<HealthReport> Health();
  Result<v1::ServerInfo> GetServerInfo();

  // Cancels every call in flight (each ends CANCELLED) and every later one
  // at its start: for an owner shutting down (a follower) that must not wait
  // out a call's deadline on a hung server. Thread-safe; cannot be undone.
  void CancelAll();

  // Dictionary versions.
  Result<v1::ListDictionariesResponse> ListDictionaries();
  Result<v1::DictionaryInfo> GetDictionary(const std::string& version);
  // The serialized dictionary (its sha256 checked against the announced one)
  // and its info. `chunk_bytes` 0 = the server's default.
  Result<std::pair<v1::DictionaryInfo, std::string>> ExportDictionary(
      const std::string& version, uint32_t chunk_bytes = 0);
  // Sends serialized dictionary bytes in chunks with their sha256.
  Result<v1::DictionaryInfo> ImportDictionary(const std::string& bytes,
                                              const v1::DictionaryInfo& announced,
                                              uint32_t chunk_bytes = 1 << 20);
  Result<v1::DictionaryInfo> ActivateDictionary(const std::string& version);
  // Blocks, calling `on_event` for each event, until the stream ends, the
  // callback returns false, or `ctx` is cancelled. No deadline (a watch is
  // long-lived); pass a context to cancel it from another thread.
  Status WatchDictionaries(bool send_current,
                           const std::function<bool(const v1::DictionaryEvent&)>& on_event,
                           grpc::ClientContext* ctx = nullptr);

  // Streams a recorded room through the Session RPC: start, then scans and
  // odometry interleaved by stamp, images in chunks, then end. `on_update`
  // sees every progressive answer; `on_sent(done, total)` reports how many
  // messages went out. Returns the final answer. The deadline covers the
  // whole session (each attempt, see ClientOptions::session_attempts; a
  // retried session reports its progress again from the start).
  Result<v1::Categorization> StreamSession(
      const v1::RecordedSession& session,
      const std::function<void(const v1::SessionUpdate&)>& on_update = nullptr,
      const std::function<void(int, int)>& on_sent = nullptr, uint32_t image_chunk_bytes = 64 << 10);
  // Streams the messages of `schedule`, each no earlier than its due time
  // after `start` (sleeping in between), and times the final answer from
  // `end`. One attempt (no retry); the deadline is the long-call one.
  Result<ScheduledAnswer> StreamScheduled(
      const SessionSchedule& schedule,
      const std::function<void(const v1::SessionUpdate&)>& on_update = nullptr);
  // Opens a Session stream and sends `start`; the rest is written as it
  // comes (SessionWriter). The deadline is the long-call one (0: none, for a
  // visit of unknown length). No retry: the caller owns the messages and
  // replays them on a new stream if it wants one.
  Result<std::unique_ptr<SessionWriter>> OpenSession(
      const v1::SessionStart& start,
      std::function<void(const v1::SessionUpdate&)> on_update = nullptr);
  // The one-shot RPC.
  Result<v1::Categorization> Categorize(const v1::RecordedSession& session);
  // Uploads a labelled session (start.category set) for training.
  Result<v1::UploadSessionResponse> UploadSession(const v1::RecordedSession& session,
                                                  uint32_t image_chunk_bytes = 64 << 10);
  // Starts a retraining and reports its progress; returns the last message
  // (with new_version). No deadline beyond the client's per-call one.
  Result<v1::RetrainProgress> Retrain(
      const v1::RetrainRequest& request,
      const std::function<void(const v1::RetrainProgress&)>& on_progress = nullptr);

  const ClientOptions& options() const { return options_; }

 private:
  // Calls in flight, so CancelAll can reach them.
  struct LiveCalls {
    std::mutex mutex;
    std::set<grpc::ClientContext*> contexts;  // guarded by mutex
    bool cancelled = false;                   // guarded by mutex
    bool Cancelled() {
      std::lock_guard<std::mutex> lock(mutex);
      return cancelled;
    }
  };
  // Unregisters a context from LiveCalls when its call is done.
  struct ContextDone {
    LiveCalls* live;
    void operator()(grpc::ClientContext* ctx) const;
  };
  using Context = std::unique_ptr<grpc::ClientContext, ContextDone>;
  // A context with the deadline and credentials of every call.
  Context NewContext(bool long_call = false) const;
  // gRPC failure → Status; "cannot reach roomcatd at ADDR" for transport errors.
  Status CallError(const grpc::Status& s, const char* rpc) const;
  // One attempt of StreamSession.
  Result<v1::Categorization> StreamSessionOnce(
      const std::vector<v1::SessionRequest>& out,
      const std::function<void(const v1::SessionUpdate&)>& on_update,
      const std::function<void(int, int)>& on_sent);

  friend class SessionWriter;

  ClientOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::RoomCategorizer::Stub> stub_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_;
  std::unique_ptr<LiveCalls> live_ = std::make_unique<LiveCalls>();
};

// "SERVING", "NOT_SERVING", ...
std::string ServingStatusName(grpc::health::v1::HealthCheckResponse::ServingStatus s);

}  // namespace roomcat::client

#endif  // ROOMCAT_CLIENT_ROOMCAT_CLIENT_H_
