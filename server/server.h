#ifndef ROOMCAT_SERVER_SERVER_H_
#define ROOMCAT_SERVER_SERVER_H_

// roomcatd: owns the gRPC server, the store and the compute pool.
// Lifecycle: Start() → (serve) → Shutdown() → Wait(). Shutdown turns health
// NOT_SERVING first, then lets in-flight calls drain until the grace deadline,
// then cancels what remains, then stops the compute pool (joining every
// thread).

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include <grpcpp/grpcpp.h>

#include "core/common/status.h"
#include "core/common/thread_pool.h"
#include "roomcat/v1/options.pb.h"
#include "server/reflection_v1.h"
#include "server/dictionary_registry.h"
#include "server/memory_trimmer.h"
#include "server/metrics.h"
#include "server/service_impl.h"
#include "storage/dictionary_store.h"
#include "storage/sqlite.h"
#include "storage/store_lock.h"
#include "storage/training_store.h"

namespace roomcat::server {

// The service name used for readiness in gRPC health checks: SERVING only
// once a dictionary is active. The empty service name ("") is liveness:
// SERVING while the process accepts calls.
inline constexpr char kHealthServiceName[] = "roomcat.v1.RoomCategorizer";

// roomcatd's exit status when RoomcatServer::Start fails: 2 when restarting
// cannot help until the operator changes the config or the data (a bad or
// missing file, a database newer than the build, an active dictionary the
// config cannot use, e.g. laser.temperature on without a learned τ), so that
// systemd's RestartPreventExitStatus=2 does not loop; this includes a store
// another roomcatd holds, a corrupt store (DATA_LOSS: failed quick_check, a
// dictionary whose bytes fail their sha256, a file that is not a database);
// 1 otherwise (the port is taken, SQLite busy, ...), which a restart may clear.
int StartFailureExitCode(const Status& status);

class RoomcatServer : public ServiceContext {
 public:
  // Opens the store (migrating it), binds the listen address and starts
  // serving. `options` must have defaults applied (server/config.h).
  static Result<std::unique_ptr<RoomcatServer>> Start(const v1::ServerOptions& options);
  ~RoomcatServer() override;

  RoomcatServer(const RoomcatServer&) = delete;
  RoomcatServer& operator=(const RoomcatServer&) = delete;

  // The bound port (the chosen one when the config asked for port 0).
  int port() const { return port_; }
  // host:port clients can dial.
  std::string address() const;
  // The Prometheus HTTP port, 0 when metrics are off.
  int metrics_port() const { return metrics_ ? metrics_->port() : 0; }
  // Follow mode: the follower (tests read its stats); null when standalone.
  Follower* follower() const { return follower_.get(); }
  // Heap trims done after idle periods (tests).
  int memory_trims() const { return trimmer_ ? trimmer_->trims() : 0; }

  // An in-process channel to this server (tests, local tools).
  std::shared_ptr<grpc::Channel> InProcessChannel();

  // Idempotent; safe from any thread (e.g. a signal-handling thread).
  void Shutdown();
  // Blocks until the server has shut down.
  void Wait();

 private:
  // ServiceContext
  std::string ActiveDictionaryVersion() const override;
  int ComputeThreads() const override;
  std::string UpstreamAddress() const override;
  DictionaryRegistry* Registry() const override { return registry_.get(); }
  const v1::ServerOptions& Options() const override { return options_; }
  ThreadPool* Compute() const override { return compute_.get(); }
  storage::TrainingStore* Training() const override { return training_.get(); }
  Retrainer* Retraining() const override { return retrainer_.get(); }
  const Authenticator* Auth() const override { return auth_.get(); }
  std::atomic<int>* ActiveSessions() const override { return &active_sessions_; }
  SessionAdmission* Admission() const override { return admission_.get(); }
  FairQueue* Fair() const override { return fair_.get(); }
  Follower* Following() const override { return follower_.get(); }

 private:
  explicit RoomcatServer(const v1::ServerOptions& options);

  const v1::ServerOptions options_;
  // Declared before db_ so it is released only after the database closed.
  std::unique_ptr<storage::StoreLock> store_lock_;
  std::unique_ptr<storage::Database> db_;
  std::unique_ptr<storage::DictionaryStore> dictionaries_;
  std::unique_ptr<storage::TrainingStore> training_;
  std::unique_ptr<DictionaryRegistry> registry_;
  std::unique_ptr<Retrainer> retrainer_;
  std::unique_ptr<Follower> follower_;
  std::unique_ptr<Authenticator> auth_;
  // Declared before the pool, so destroyed after it: the pool's last queued
  // tasks run through the fair queue.
  std::unique_ptr<FairQueue> fair_;
  std::unique_ptr<ThreadPool> compute_;
  std::unique_ptr<RoomCategorizerService> service_;
  mutable std::atomic<int> active_sessions_{0};
  std::unique_ptr<SessionAdmission> admission_;
  std::unique_ptr<ReflectionV1Service> reflection_v1_;  // grpc.reflection.v1
  // Before server_: the interceptors it runs point at it.
  std::unique_ptr<ServerMetrics> metrics_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<IdleMemoryTrimmer> trimmer_;  // after server_: stopped first
  int port_ = 0;
  std::once_flag shutdown_once_;
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_SERVER_H_
