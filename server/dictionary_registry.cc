#include "server/dictionary_registry.h"

#include "core/common/logging.h"

namespace roomcat::server {
namespace {

v1::DictionaryEvent Event(const v1::DictionaryInfo& info, v1::DictionaryEvent::Kind kind) {
  v1::DictionaryEvent e;
  *e.mutable_info() = info;
  e.set_kind(kind);
  return e;
}

v1::DictionaryParameters LearnedParameters(const v1::Dictionary& content) {
  v1::DictionaryParameters p;
  p.set_feature_extractor(content.feature_extractor());
  if (content.has_feature_config()) *p.mutable_feature_config() = content.feature_config();
  p.set_vision_temperature(content.vision_temperature());
  p.set_laser_weight(content.laser_weight());
  p.set_laser_temperature_mean_vote(content.laser_temperature_mean_vote());
  p.set_laser_temperature_best_vote(content.laser_temperature_best_vote());
  *p.mutable_laser_recall_balance() = content.laser_recall_balance();
  *p.mutable_fusion() = content.fusion();
  return p;
}

}  // namespace

Status DictionaryRegistry::LoadActiveFromStore() {
  RC_ASSIGN_OR_RETURN(const std::string version, store_->ActiveVersion());
  if (version.empty()) return Status::Ok();
  RC_ASSIGN_OR_RETURN(auto loaded, Activate(version));
  Logger("server")->info("active dictionary {} loaded", loaded.version());
  return Status::Ok();
}

std::shared_ptr<const LoadedDictionary> DictionaryRegistry::Active() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return active_;
}

std::string DictionaryRegistry::ActiveVersion() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return active_ ? active_->info.version() : std::string();
}

Result<v1::DictionaryInfo> DictionaryRegistry::Put(const v1::Dictionary& content,
                                                   const storage::PutDictionaryOptions& options) {
  RC_ASSIGN_OR_RETURN(v1::DictionaryInfo info, store_->Put(content, options));
  RememberParameters(info.version(), content);
  Notify(Event(info, v1::DictionaryEvent::CREATED));
  return info;
}

Result<v1::DictionaryInfo> DictionaryRegistry::PutSerialized(
    const std::string& bytes, const std::string& sha256,
    const storage::PutDictionaryOptions& options) {
  RC_ASSIGN_OR_RETURN(v1::DictionaryInfo info, store_->PutSerialized(bytes, sha256, options));
  Notify(Event(info, v1::DictionaryEvent::CREATED));
  return info;
}

Result<v1::DictionaryInfo> DictionaryRegistry::Activate(const std::string& version) {
  std::lock_guard<std::mutex> one_at_a_time(activate_mutex_);
  // Load and check everything before anything changes.
  auto loaded = std::make_shared<LoadedDictionary>();
  RC_ASSIGN_OR_RETURN(loaded->info, store_->GetInfo(version));
  RC_ASSIGN_OR_RETURN(const v1::Dictionary content, store_->Load(version));
  const std::string context = "dictionary " + version + " cannot be activated";
  RC_RETURN_IF_ERROR(storage::ValidateDictionary(content).WithContext(context));
  auto model = categorize::ModelFromProto(content);
  if (!model.ok()) return model.status().WithContext(context);
  auto runtime = categorize::ModelRuntime::Create(
      std::make_shared<const categorize::RoomModel>(std::move(*model)), runtime_options_, compute_);
  if (!runtime.ok()) return runtime.status().WithContext(context);
  loaded->runtime = std::move(*runtime);
  RC_RETURN_IF_ERROR(store_->Activate(version));
  loaded->info.set_active(true);
  RememberParameters(version, content);
  std::function<void(bool)> readiness;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    active_ = loaded;  // the old one lives on in whoever still holds it
    readiness = readiness_;
  }
  if (readiness) readiness(true);
  Logger("server")->info("dictionary {} is active: {}", version, loaded->runtime->Describe());
  Notify(Event(loaded->info, v1::DictionaryEvent::ACTIVATED));
  return loaded->info;
}

void DictionaryRegistry::RememberParameters(const std::string& version,
                                            const v1::Dictionary& content) {
  v1::DictionaryParameters p = LearnedParameters(content);
  std::lock_guard<std::mutex> lock(mutex_);
  parameters_[version] = std::move(p);
}

Result<v1::DictionaryParameters> DictionaryRegistry::Parameters(const std::string& version) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = parameters_.find(version); it != parameters_.end()) return it->second;
  }
  // Imported (PutSerialized keeps the bytes as they came) or stored by an
  // earlier process: read once.
  RC_ASSIGN_OR_RETURN(const v1::Dictionary content, store_->Load(version));
  RememberParameters(version, content);
  return LearnedParameters(content);
}

int DictionaryRegistry::Subscribe(Listener listener) {
  std::lock_guard<std::mutex> lock(listeners_mutex_);
  const int id = next_listener_++;
  listeners_.emplace(id, std::move(listener));
  return id;
}

void DictionaryRegistry::Unsubscribe(int id) {
  std::lock_guard<std::mutex> lock(listeners_mutex_);
  listeners_.erase(id);
}

void DictionaryRegistry::CloseAll() {
  std::lock_guard<std::mutex> lock(listeners_mutex_);
  v1::DictionaryEvent end;
  for (auto& [id, listener] : listeners_) listener(end);
  listeners_.clear();
}

void DictionaryRegistry::SetReadinessCallback(std::function<void(bool)> callback) {
  bool ready;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    readiness_ = callback;
    ready = active_ != nullptr;
  }
  if (callback) callback(ready);
}

void DictionaryRegistry::Notify(const v1::DictionaryEvent& event) {
  std::lock_guard<std::mutex> lock(listeners_mutex_);
  for (auto& [id, listener] : listeners_) listener(event);
}

}  // namespace roomcat::server
