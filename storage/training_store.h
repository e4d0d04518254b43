#ifndef ROOMCAT_STORAGE_TRAINING_STORE_H_
#define ROOMCAT_STORAGE_TRAINING_STORE_H_

// Labelled training sessions and the parts extracted from them (LMVGs,
// vision features), kept for retraining (SPEC §12). A session and its parts
// are written in one transaction: all or nothing.

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/common/status.h"
#include "roomcat/v1/training.pb.h"
#include "storage/sqlite.h"

namespace roomcat::storage {

enum class Modality { kLaser, kVision };
const char* ModalityName(Modality m);

struct TrainingPart {
  Modality modality = Modality::kLaser;
  std::string payload;  // serialized roomcat.v1.Lmvg, or packed float features
};

struct StoredPart {
  std::int64_t id = 0;
  std::string robot_id;
  std::string session_id;
  std::string category;
  std::string flat_id;
  TrainingPart part;
};

// A recorded session a follower has not forwarded upstream yet.
struct UnforwardedSession {
  std::string robot_id;
  std::string session_id;
  std::string recorded;  // serialized roomcat.v1.RecordedSession
};

// Session ids are unique per robot (SPEC §12): a session is named by
// (robot_id, session_id) everywhere in the store.
class TrainingStore {
 public:
  virtual ~TrainingStore() = default;

  // ALREADY_EXISTS when the robot already stored this session id;
  // INVALID_ARGUMENT for an empty session id or category. `recorded` is the serialized
  // roomcat.v1.RecordedSession (kept so retraining can relearn everything).
  virtual Status PutSession(const v1::TrainingSessionInfo& info,
                            const std::vector<TrainingPart>& parts,
                            const std::string& recorded = {}) = 0;
  // The recorded sessions, oldest first (empty blobs are skipped, and so is,
  // with a warning naming it, one whose bytes fail their stored sha256).
  virtual Result<std::vector<std::string>> LoadRecordedSessions() = 0;
  virtual Result<std::vector<v1::TrainingSessionInfo>> ListSessions() = 0;

  // Fleet follow mode: recorded sessions not yet forwarded upstream, oldest
  // first, at most `limit`; sessions failing their sha256 are skipped with a
  // warning.
  virtual Result<std::vector<UnforwardedSession>> LoadUnforwarded(int limit) = 0;
  // Marks a session forwarded (idempotent; NOT_FOUND for an unknown one).
  virtual Status MarkForwarded(const std::string& robot_id, const std::string& session_id,
                               std::int64_t unix_ms) = 0;
  // Parts of one modality, in insertion order.
  virtual Result<std::vector<StoredPart>> LoadParts(Modality modality) = 0;
  virtual Result<std::int64_t> CountParts(Modality modality) = 0;
};

std::unique_ptr<TrainingStore> NewSqliteTrainingStore(Database* db);

}  // namespace roomcat::storage

#endif  // ROOMCAT_STORAGE_TRAINING_STORE_H_
