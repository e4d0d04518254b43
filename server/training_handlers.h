#ifndef ROOMCAT_SERVER_TRAINING_HANDLERS_H_
#define ROOMCAT_SERVER_TRAINING_HANDLERS_H_

// UploadSession (labelled sessions for training) and Retrain (a new
// dictionary version learned from every stored session, progress streamed).

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "core/categorize/trainer.h"
#include "roomcat/v1/options.pb.h"
#include "roomcat/v1/service.grpc.pb.h"
#include "server/auth.h"
#include "server/dictionary_registry.h"
#include "storage/training_store.h"

namespace roomcat::server {

grpc::ServerReadReactor<v1::SessionRequest>* NewUploadReactor(storage::TrainingStore* store,
                                                              const v1::ServerOptions& options,
                                                              v1::UploadSessionResponse* response,
                                                              Caller caller,
                                                              std::function<void()> on_stored);

// Runs at most one retraining at a time on its own thread (joined in
// Shutdown), using the compute pool for the parallel parts. A cancelled call
// or a shutdown stops the run at its next check; nothing is stored then.
class Retrainer {
 public:
  // `features_configured`: the config gave vision.feature_config, so a
  // from-scratch run describes images with it; else it takes the active
  // dictionary's when that was made with the configured model file.
  Retrainer(storage::TrainingStore* store, DictionaryRegistry* registry,
            categorize::TrainerOptions options, ThreadPool* compute,
            bool features_configured = false)
      : store_(store),
        registry_(registry),
        options_(std::move(options)),
        compute_(compute),
        features_configured_(features_configured) {}
  ~Retrainer() { Shutdown(); }

  grpc::ServerWriteReactor<v1::RetrainProgress>* NewReactor(const v1::RetrainRequest& request);
  void Shutdown();

 private:
  storage::TrainingStore* store_;
  DictionaryRegistry* registry_;
  const categorize::TrainerOptions options_;
  ThreadPool* compute_;
  const bool features_configured_;
  std::mutex mutex_;
  std::thread worker_;       // guarded by mutex_
  bool running_ = false;     // guarded by mutex_
  bool shut_down_ = false;   // guarded by mutex_
  std::atomic<bool> stopping_{false};  // polled by the running training
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_TRAINING_HANDLERS_H_
