#include "storage/training_store.h"

#include "core/common/logging.h"
#include "storage/sha256.h"

namespace roomcat::storage {
namespace {

// A recorded session whose bytes no longer match the sha256 stored with them
// is never learned from nor forwarded: skipped, with a warning naming it.
bool RecordedIntact(const std::string& robot_id, const std::string& session_id,
                    const std::string& recorded, const std::string& sha256) {
  if (Sha256Hex(recorded) == sha256) return true;
  Logger("storage")->warn(
      "training session '{}' of robot '{}' does not match its stored sha256: skipped "
      "(corrupt; roomcatd --check-store lists every damaged row)",
      session_id, robot_id);
  return false;
}

class SqliteTrainingStore final : public TrainingStore {
 public:
  explicit SqliteTrainingStore(Database* db) : db_(db) {}

  Status PutSession(const v1::TrainingSessionInfo& info,
                    const std::vector<TrainingPart>& parts,
                    const std::string& recorded) override {
    if (info.session_id().empty()) return InvalidArgumentError("training session has no id");
    if (info.category().empty()) {
      return InvalidArgumentError("training session " + info.session_id() + " has no category");
    }
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(Transaction tx, db_->BeginImmediate());
    {
      RC_ASSIGN_OR_RETURN(auto exists, db_->Prepare("SELECT 1 FROM training_sessions WHERE "
                                                    "robot_id=? AND session_id=?"));
      RC_RETURN_IF_ERROR(exists->BindText(1, info.robot_id()));
      RC_RETURN_IF_ERROR(exists->BindText(2, info.session_id()));
      RC_ASSIGN_OR_RETURN(const bool row, exists->Step());
      if (row) {
        return AlreadyExistsError("training session '" + info.session_id() + "' of robot '" +
                                  info.robot_id() + "' is already stored");
      }
    }
    {
      RC_ASSIGN_OR_RETURN(auto ins, db_->Prepare(
                                        "INSERT INTO training_sessions(session_id, robot_id, "
                                        "category, flat_id, received_unix_ms, info, recorded, "
                                        "recorded_sha256) VALUES(?, ?, ?, ?, ?, ?, ?, ?)"));
      RC_RETURN_IF_ERROR(ins->BindText(1, info.session_id()));
      RC_RETURN_IF_ERROR(ins->BindText(2, info.robot_id()));
      RC_RETURN_IF_ERROR(ins->BindText(3, info.category()));
      RC_RETURN_IF_ERROR(ins->BindText(4, info.flat_id()));
      RC_RETURN_IF_ERROR(ins->BindInt(5, info.received_unix_ms()));
      RC_RETURN_IF_ERROR(ins->BindBlob(6, info.SerializeAsString()));
      RC_RETURN_IF_ERROR(ins->BindBlob(7, recorded));
      RC_RETURN_IF_ERROR(ins->BindText(8, Sha256Hex(recorded)));
      RC_RETURN_IF_ERROR(ins->Run());
    }
    for (const TrainingPart& p : parts) {
      RC_ASSIGN_OR_RETURN(auto ins, db_->Prepare(
                                        "INSERT INTO training_parts(robot_id, session_id, "
                                        "modality, category, part) VALUES(?, ?, ?, ?, ?)"));
      RC_RETURN_IF_ERROR(ins->BindText(1, info.robot_id()));
      RC_RETURN_IF_ERROR(ins->BindText(2, info.session_id()));
      RC_RETURN_IF_ERROR(ins->BindText(3, ModalityName(p.modality)));
      RC_RETURN_IF_ERROR(ins->BindText(4, info.category()));
      RC_RETURN_IF_ERROR(ins->BindBlob(5, p.payload));
      RC_RETURN_IF_ERROR(ins->Run());
    }
    return tx.Commit();
  }

  Result<std::vector<v1::TrainingSessionInfo>> ListSessions() override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(auto stmt, db_->Prepare(
                                       "SELECT info FROM training_sessions "
                                       "ORDER BY received_unix_ms, robot_id, session_id"));
    std::vector<v1::TrainingSessionInfo> out;
    for (;;) {
      RC_ASSIGN_OR_RETURN(const bool row, stmt->Step());
      if (!row) break;
      v1::TrainingSessionInfo info;
      if (!info.ParseFromString(stmt->ColumnBlob(0))) {
        return DataLossError("stored training session info is corrupt");
      }
      out.push_back(std::move(info));
    }
    return out;
  }

  Result<std::vector<UnforwardedSession>> LoadUnforwarded(int limit) override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(auto stmt, db_->Prepare(
                                       "SELECT s.session_id, s.recorded, s.robot_id, s.recorded_sha256 "
                                       "FROM training_sessions s "
                                       "LEFT JOIN upstream_forwarded f USING(robot_id, session_id) "
                                       "WHERE f.session_id IS NULL AND length(s.recorded) > 0 "
                                       "ORDER BY s.received_unix_ms, s.robot_id, s.session_id"));
    // No LIMIT in SQL: corrupt sessions are skipped, and must not fill the
    // batch and hold back every intact one behind them.
    std::vector<UnforwardedSession> out;
    while (static_cast<int>(out.size()) < limit) {
      RC_ASSIGN_OR_RETURN(const bool row, stmt->Step());
      if (!row) break;
      std::string recorded = stmt->ColumnBlob(1);
      if (!RecordedIntact(stmt->ColumnText(2), stmt->ColumnText(0), recorded,
                          stmt->ColumnText(3))) {
        continue;
      }
      out.push_back({.robot_id = stmt->ColumnText(2),
                     .session_id = stmt->ColumnText(0),
                     .recorded = std::move(recorded)});
    }
    return out;
  }

  Status MarkForwarded(const std::string& robot_id, const std::string& session_id,
                       std::int64_t unix_ms) override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(Transaction tx, db_->BeginImmediate());
    {
      RC_ASSIGN_OR_RETURN(auto exists, db_->Prepare("SELECT 1 FROM training_sessions WHERE "
                                                    "robot_id=? AND session_id=?"));
      RC_RETURN_IF_ERROR(exists->BindText(1, robot_id));
      RC_RETURN_IF_ERROR(exists->BindText(2, session_id));
      RC_ASSIGN_OR_RETURN(const bool row, exists->Step());
      if (!row) {
        return NotFoundError("no training session '" + session_id + "' of robot '" + robot_id +
                             "'");
      }
    }
    {
      RC_ASSIGN_OR_RETURN(auto ins, db_->Prepare(
                                        "INSERT OR IGNORE INTO upstream_forwarded(robot_id, "
                                        "session_id, forwarded_unix_ms) VALUES(?, ?, ?)"));
      RC_RETURN_IF_ERROR(ins->BindText(1, robot_id));
      RC_RETURN_IF_ERROR(ins->BindText(2, session_id));
      RC_RETURN_IF_ERROR(ins->BindInt(3, unix_ms));
      RC_RETURN_IF_ERROR(ins->Run());
    }
    return tx.Commit();
  }

  Result<std::vector<std::string>> LoadRecordedSessions() override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(auto stmt, db_->Prepare(
                                       "SELECT recorded, robot_id, session_id, recorded_sha256 "
                                       "FROM training_sessions WHERE "
                                       "length(recorded) > 0 ORDER BY received_unix_ms, "
                                       "robot_id, session_id"));
    std::vector<std::string> out;
    for (;;) {
      RC_ASSIGN_OR_RETURN(const bool row, stmt->Step());
      if (!row) break;
      std::string recorded = stmt->ColumnBlob(0);
      if (!RecordedIntact(stmt->ColumnText(1), stmt->ColumnText(2), recorded,
                          stmt->ColumnText(3))) {
        continue;
      }
      out.push_back(std::move(recorded));
    }
    return out;
  }

  Result<std::vector<StoredPart>> LoadParts(Modality modality) override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(auto stmt, db_->Prepare(
                                       "SELECT p.id, p.session_id, p.category, s.flat_id, p.part, "
                                       "p.robot_id FROM training_parts p JOIN training_sessions s "
                                       "USING(robot_id, session_id) WHERE p.modality=? "
                                       "ORDER BY p.id"));
    RC_RETURN_IF_ERROR(stmt->BindText(1, ModalityName(modality)));
    std::vector<StoredPart> out;
    for (;;) {
      RC_ASSIGN_OR_RETURN(const bool row, stmt->Step());
      if (!row) break;
      StoredPart p;
      p.id = stmt->ColumnInt(0);
      p.session_id = stmt->ColumnText(1);
      p.category = stmt->ColumnText(2);
      p.flat_id = stmt->ColumnText(3);
      p.part.modality = modality;
      p.part.payload = stmt->ColumnBlob(4);
      p.robot_id = stmt->ColumnText(5);
      out.push_back(std::move(p));
    }
    return out;
  }

  Result<std::int64_t> CountParts(Modality modality) override {
    std::lock_guard<std::mutex> lock(db_->operation_mutex());
    RC_ASSIGN_OR_RETURN(auto stmt,
                        db_->Prepare("SELECT count(*) FROM training_parts WHERE modality=?"));
    RC_RETURN_IF_ERROR(stmt->BindText(1, ModalityName(modality)));
    RC_ASSIGN_OR_RETURN(const bool row, stmt->Step());
    return row ? stmt->ColumnInt(0) : 0;
  }

 private:
  Database* db_;
};

}  // namespace

const char* ModalityName(Modality m) { return m == Modality::kLaser ? "laser" : "vision"; }

std::unique_ptr<TrainingStore> NewSqliteTrainingStore(Database* db) {
  return std::make_unique<SqliteTrainingStore>(db);
}

}  // namespace roomcat::storage
