#ifndef ROOMCAT_SERVER_FOLLOWER_H_
#define ROOMCAT_SERVER_FOLLOWER_H_

// Fleet follow mode (SPEC §12, config `upstream_address`): this roomcatd
// watches an upstream roomcatd, imports every dictionary version it has
// (content-addressed: an already stored version is never fetched twice) and
// activates whatever the upstream activates; and it forwards the labelled
// sessions robots upload here to the upstream, where retraining happens.
//
// Both loops survive an upstream that is down or restarting: every failure
// waits an exponentially growing, jittered backoff (upstream.initial_backoff_s
// doubling to upstream.max_backoff_s) and starts over; a connection that
// worked resets it. An upstream that cannot be reached at all (UNAVAILABLE:
// down, restarting, cut off) is tried again at least every
// upstream.keepalive_s, so a healed partition is noticed within seconds
// however long it lasted. Which sessions were forwarded is kept in the store,
// so a restart of either side neither loses nor duplicates one (a session the
// upstream already has counts as forwarded).
//
// The watch stream is quiet for hours, so a connection that died without a
// reset (a partition) would go unnoticed: the channel pings the upstream
// every upstream.keepalive_s and drops the connection when an ack takes
// longer than upstream.keepalive_timeout_s. While the stream is not open, or
// the upstream's active version is not the one served here, the follower is
// behind (Stats, metrics, GetServerInfo) and keeps serving what it has
// (docs/spec.md §12).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "client/roomcat_client.h"
#include "core/common/status.h"
#include "roomcat/v1/options.pb.h"
#include "server/dictionary_registry.h"
#include "storage/training_store.h"

namespace roomcat::server {

struct FollowerStats {
  int64_t connections = 0;        // watch streams opened
  int64_t imported = 0;           // versions fetched and stored
  int64_t activated = 0;          // upstream activations applied here
  int64_t forwarded = 0;          // sessions handed upstream (incl. ones it had or refused)
  std::string last_error;         // the latest failure, "" after a success
  bool connected = false;         // the upstream answered and its watch has not ended since
  // Not connected, or the upstream's active version (as last seen) is not
  // the one active here. An upstream with none active is nothing to catch up on.
  bool behind = true;
  std::string upstream_active_sha256;  // as last seen ("" none, or never connected)
  double contact_age_s = 0;  // 0 while connected, else seconds since the connection was lost (or since Start)
};

class Follower {
 public:
  // `options` with defaults applied; `upstream_address()` must be set.
  Follower(const v1::ServerOptions& options, DictionaryRegistry* registry,
           storage::TrainingStore* training);
  ~Follower();

  Follower(const Follower&) = delete;
  Follower& operator=(const Follower&) = delete;

  // Starts the watch and forwarding threads.
  Status Start();
  // Cancels the watch, wakes both threads and joins them. Idempotent.
  void Shutdown();

  // Wakes the forwarding loop now (a session was just uploaded).
  void SessionStored();

  FollowerStats Stats() const;

 private:
  void WatchLoop();
  void ForwardLoop();
  // One watch stream from connect to end: OK only on shutdown.
  Status FollowOnce(bool* connected);
  // Content sha256 -> our version of that dictionary.
  using LocalVersions = std::map<std::string, std::string>;
  // Makes the upstream `info` present here (importing it if no local version
  // has its content, and recording the import in `local`); activates it when
  // `activate`.
  Status Sync(const v1::DictionaryInfo& info, bool activate, LocalVersions* local);
  // Forwards what is pending; the number forwarded.
  Result<int> ForwardPending();
  // Waits `seconds` or until shutdown; false on shutdown.
  bool SleepFor(double seconds);
  // The jittered wait for this failure (at most `cap`); doubles *backoff.
  double NextBackoff(double* backoff, double cap) const;
  // The upstream answered: connected, and (when `active` is set) its active
  // dictionary has that sha256 ("" none).
  void Contact(const std::string* active);
  void Disconnected();

  const v1::ServerOptions options_;
  const std::string origin_;  // "upstream:<addr>"
  DictionaryRegistry* const registry_;
  storage::TrainingStore* const training_;
  std::unique_ptr<client::RoomcatClient> upstream_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;                      // guarded by mutex_
  bool forward_requested_ = false;             // guarded by mutex_
  grpc::ClientContext* watch_ctx_ = nullptr;   // guarded by mutex_: the open watch
  FollowerStats stats_;                        // guarded by mutex_
  // When connected last turned false (or Start): contact_age_s counts from it.
  std::chrono::steady_clock::time_point lost_at_;  // guarded by mutex_
  std::thread watch_thread_;
  std::thread forward_thread_;
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_FOLLOWER_H_
