#ifndef ROOMCAT_SERVER_DICTIONARY_REGISTRY_H_
#define ROOMCAT_SERVER_DICTIONARY_REGISTRY_H_

// The server's view of dictionary versions: the store plus the one active,
// loaded version, and the subscribers that watch for new versions.
//
// Activation loads and checks the new version completely before it replaces
// the old one; callers that took the old one (sessions in flight) keep it
// alive through their shared_ptr and finish on it.

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "core/categorize/model.h"
#include "core/common/status.h"
#include "roomcat/v1/dictionary.pb.h"
#include "roomcat/v1/service.pb.h"
#include "storage/dictionary_store.h"

namespace roomcat::server {

// An active dictionary, loaded, validated and compiled for categorization;
// immutable once published.
struct LoadedDictionary {
  v1::DictionaryInfo info;
  std::shared_ptr<const categorize::ModelRuntime> runtime;
};

class DictionaryRegistry {
 public:
  using Listener = std::function<void(const v1::DictionaryEvent&)>;

  // `compute` runs graph matching for the compiled runtimes.
  DictionaryRegistry(storage::DictionaryStore* store, categorize::RuntimeOptions runtime_options,
                     ThreadPool* compute)
      : store_(store), runtime_options_(std::move(runtime_options)), compute_(compute) {}

  // Loads the version the store marks active, if any (server start).
  Status LoadActiveFromStore();

  // The active dictionary, or null when none is.
  std::shared_ptr<const LoadedDictionary> Active() const;
  std::string ActiveVersion() const;

  // Stores a new version (train, retrain, import) and tells watchers.
  Result<v1::DictionaryInfo> Put(const v1::Dictionary& content,
                                 const storage::PutDictionaryOptions& options);
  Result<v1::DictionaryInfo> PutSerialized(const std::string& bytes, const std::string& sha256,
                                           const storage::PutDictionaryOptions& options);

  // Loads `version`, records it as active in the store, swaps it in, tells
  // watchers. The old version stays alive while anyone holds it.
  Result<v1::DictionaryInfo> Activate(const std::string& version);

  storage::DictionaryStore* store() const { return store_; }

  // What training learned besides the exemplars (GetDictionary's
  // `parameters`, without `served`). Versions are immutable, so each is read
  // from the store at most once: Put and Activate record it from the content
  // they already hold, and a version first asked for here is loaded once.
  Result<v1::DictionaryParameters> Parameters(const std::string& version);

  // Watchers. Listeners are called with the registry's listener lock held:
  // they must only enqueue. Unsubscribe() returns once no call is running.
  int Subscribe(Listener listener);
  void Unsubscribe(int id);
  // Called on shutdown: every listener gets a final call with kind
  // KIND_UNSPECIFIED, meaning "the stream ends".
  void CloseAll();

  // Called whenever readiness may have changed (true: a dictionary is active).
  void SetReadinessCallback(std::function<void(bool)> callback);

 private:
  void Notify(const v1::DictionaryEvent& event);
  void RememberParameters(const std::string& version, const v1::Dictionary& content);

  storage::DictionaryStore* const store_;
  const categorize::RuntimeOptions runtime_options_;
  ThreadPool* const compute_;
  mutable std::mutex mutex_;
  std::shared_ptr<const LoadedDictionary> active_;  // guarded by mutex_
  std::function<void(bool)> readiness_;            // guarded by mutex_
  std::map<std::string, v1::DictionaryParameters> parameters_;  // guarded by mutex_
  std::mutex activate_mutex_;  // one activation at a time

  std::mutex listeners_mutex_;
  std::map<int, Listener> listeners_;  // guarded by listeners_mutex_
  int next_listener_ = 1;              // guarded by listeners_mutex_
};

}  // namespace roomcat::server

#endif  // ROOMCAT_SERVER_DICTIONARY_REGISTRY_H_
