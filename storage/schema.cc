#include "storage/schema.h"

#include <sqlite3.h>

#include "core/common/logging.h"
#include "storage/sha256.h"

namespace roomcat::storage {
namespace {

void Sha256SqlFunction(sqlite3_context* ctx, int, sqlite3_value** argv) {
  const void* b = sqlite3_value_blob(argv[0]);
  const int n = sqlite3_value_bytes(argv[0]);
  const std::string hex =
      Sha256Hex(std::string_view(static_cast<const char*>(b), b ? static_cast<std::size_t>(n) : 0));
  sqlite3_result_text(ctx, hex.c_str(), static_cast<int>(hex.size()), SQLITE_TRANSIENT);
}

// roomcat_sha256(blob): lower-case hex, the same as Sha256Hex.
Status RegisterSha256Function(Database& db) {
  const int rc = sqlite3_create_function_v2(db.raw(), "roomcat_sha256", 1,
                                            SQLITE_UTF8 | SQLITE_DETERMINISTIC, nullptr,
                                            &Sha256SqlFunction, nullptr, nullptr, nullptr);
  return rc == SQLITE_OK ? Status::Ok()
                         : SqliteError(rc, "register roomcat_sha256", db.ErrorMessage());
}

// The messages of PRAGMA quick_check / integrity_check ("ok" alone when sound).
Result<std::vector<std::string>> RunCheck(Database& db, const std::string& pragma) {
  RC_ASSIGN_OR_RETURN(auto stmt, db.Prepare(pragma));
  std::vector<std::string> out;
  for (;;) {
    RC_ASSIGN_OR_RETURN(const bool row, stmt->Step());
    if (!row) break;
    out.push_back(stmt->ColumnText(0));
  }
  if (out.size() == 1 && out[0] == "ok") out.clear();
  return out;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string m;
  for (const auto& l : lines) m += (m.empty() ? "" : "; ") + l;
  return m;
}

constexpr Migration kMigrations[] = {
    {1, "dictionaries, training sessions and parts, affinity cache", R"sql(
CREATE TABLE dictionaries(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  version TEXT NOT NULL UNIQUE,
  content_sha256 TEXT NOT NULL,
  created_unix_ms INTEGER NOT NULL,
  parent_version TEXT NOT NULL DEFAULT '',
  origin TEXT NOT NULL DEFAULT '',
  info BLOB NOT NULL,       -- roomcat.v1.DictionaryInfo (without 'active')
  content BLOB NOT NULL     -- roomcat.v1.Dictionary, serialized
);
CREATE TABLE active_dictionary(
  singleton INTEGER PRIMARY KEY CHECK (singleton = 1),
  version TEXT NOT NULL REFERENCES dictionaries(version)
);
CREATE TABLE training_sessions(
  session_id TEXT PRIMARY KEY,
  robot_id TEXT NOT NULL,
  category TEXT NOT NULL,
  flat_id TEXT NOT NULL DEFAULT '',
  received_unix_ms INTEGER NOT NULL,
  info BLOB NOT NULL        -- roomcat.v1.TrainingSessionInfo
);
CREATE TABLE training_parts(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  session_id TEXT NOT NULL REFERENCES training_sessions(session_id) ON DELETE CASCADE,
  modality TEXT NOT NULL CHECK (modality IN ('laser', 'vision')),
  category TEXT NOT NULL,
  part BLOB NOT NULL        -- roomcat.v1.Lmvg or a float feature vector
);
CREATE INDEX training_parts_by_session ON training_parts(session_id);
CREATE TABLE affinities(
  key_a TEXT NOT NULL,
  key_b TEXT NOT NULL,
  psi REAL NOT NULL,
  PRIMARY KEY (key_a, key_b)
) WITHOUT ROWID;
)sql"},
    {2, "dictionary versions are immutable", R"sql(
CREATE TRIGGER dictionaries_immutable BEFORE UPDATE ON dictionaries
BEGIN SELECT RAISE(ABORT, 'dictionary versions are immutable'); END;
CREATE TRIGGER dictionaries_undeletable BEFORE DELETE ON dictionaries
BEGIN SELECT RAISE(ABORT, 'dictionary versions are never deleted'); END;
)sql"},
    {3, "raw recorded training sessions (retraining relearns the vocabulary)", R"sql(
ALTER TABLE training_sessions ADD COLUMN recorded BLOB NOT NULL DEFAULT x'';
)sql"},
    {4, "sessions a follower has forwarded upstream (survives restarts)", R"sql(
CREATE TABLE upstream_forwarded(
  session_id TEXT PRIMARY KEY REFERENCES training_sessions(session_id) ON DELETE CASCADE,
  forwarded_unix_ms INTEGER NOT NULL
) WITHOUT ROWID;
)sql"},
    // roomcat_sha256() is registered by OpenRoomcatDatabase; the rows stored
    // before this step get theirs here (trusting them as they are now).
    {5, "training sessions carry the sha256 of their recorded bytes", R"sql(
ALTER TABLE training_sessions ADD COLUMN recorded_sha256 TEXT NOT NULL DEFAULT '';
UPDATE training_sessions SET recorded_sha256 = roomcat_sha256(recorded);
)sql"},
    // Session ids are unique per robot (session.proto), not globally: the
    // tables that name a session are rebuilt keyed by (robot_id, session_id).
    // Children go first, so dropping the old parent cascades to nothing.
    {6, "training sessions are keyed by (robot_id, session_id)", R"sql(
CREATE TABLE training_sessions_v6(
  robot_id TEXT NOT NULL,
  session_id TEXT NOT NULL,
  category TEXT NOT NULL,
  flat_id TEXT NOT NULL DEFAULT '',
  received_unix_ms INTEGER NOT NULL,
  info BLOB NOT NULL,       -- roomcat.v1.TrainingSessionInfo
  recorded BLOB NOT NULL DEFAULT x'',
  recorded_sha256 TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (robot_id, session_id)
);
INSERT INTO training_sessions_v6(robot_id, session_id, category, flat_id, received_unix_ms,
                                 info, recorded, recorded_sha256)
  SELECT robot_id, session_id, category, flat_id, received_unix_ms, info, recorded,
         recorded_sha256 FROM training_sessions;
CREATE TABLE training_parts_v6(
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  robot_id TEXT NOT NULL,
  session_id TEXT NOT NULL,
  modality TEXT NOT NULL CHECK (modality IN ('laser', 'vision')),
  category TEXT NOT NULL,
  part BLOB NOT NULL,       -- roomcat.v1.Lmvg or a float feature vector
  FOREIGN KEY (robot_id, session_id) REFERENCES training_sessions_v6(robot_id, session_id)
    ON DELETE CASCADE
);
INSERT INTO training_parts_v6(id, robot_id, session_id, modality, category, part)
  SELECT p.id, s.robot_id, p.session_id, p.modality, p.category, p.part
  FROM training_parts p JOIN training_sessions s USING(session_id);
CREATE TABLE upstream_forwarded_v6(
  robot_id TEXT NOT NULL,
  session_id TEXT NOT NULL,
  forwarded_unix_ms INTEGER NOT NULL,
  PRIMARY KEY (robot_id, session_id),
  FOREIGN KEY (robot_id, session_id) REFERENCES training_sessions_v6(robot_id, session_id)
    ON DELETE CASCADE
) WITHOUT ROWID;
INSERT INTO upstream_forwarded_v6(robot_id, session_id, forwarded_unix_ms)
  SELECT s.robot_id, f.session_id, f.forwarded_unix_ms
  FROM upstream_forwarded f JOIN training_sessions s USING(session_id);
DROP TABLE upstream_forwarded;
DROP TABLE training_parts;
DROP TABLE training_sessions;
ALTER TABLE training_sessions_v6 RENAME TO training_sessions;
ALTER TABLE training_parts_v6 RENAME TO training_parts;
ALTER TABLE upstream_forwarded_v6 RENAME TO upstream_forwarded;
CREATE INDEX training_parts_by_session ON training_parts(robot_id, session_id);
)sql"},
};

}  // namespace

std::span<const Migration> RoomcatMigrations() { return kMigrations; }
// 6: code older than schema 5 would store sessions without a sha256, which
// this code then refuses to learn from; older than 6 looks sessions up by
// session id alone.
int RoomcatCompatibleVersion() { return 6; }

Result<std::unique_ptr<Database>> OpenRoomcatDatabase(const std::filesystem::path& path,
                                                       const DatabaseOptions& options) {
  RC_ASSIGN_OR_RETURN(auto db, Database::Open(path, options));
  RC_RETURN_IF_ERROR(RegisterSha256Function(*db));
  RC_RETURN_IF_ERROR(Migrate(*db, kAppId, RoomcatMigrations(), RoomcatCompatibleVersion()));
  return db;
}

Status QuickCheckStore(Database& db, int max_errors) {
  auto problems = RunCheck(db, "PRAGMA quick_check(" + std::to_string(max_errors) + ")");
  if (!problems.ok()) return problems.status().WithContext("quick_check of " + db.path().string());
  if (!problems->empty()) {
    return DataLossError("store " + db.path().string() + " is corrupt (quick_check: " +
                         Joined(*problems) + "): restore it from a backup (roomcatd --check-store " +
                         "lists what is damaged)");
  }
  return Status::Ok();
}

Result<std::vector<std::string>> CheckStore(Database& db) {
  std::vector<std::string> problems;
  auto integrity = RunCheck(db, "PRAGMA integrity_check");
  if (!integrity.ok()) {
    problems.push_back("integrity_check: " + integrity.status().ToString());
    return problems;  // the tables below cannot be trusted to read
  }
  for (const auto& line : *integrity) problems.push_back("integrity_check: " + line);
  {
    RC_ASSIGN_OR_RETURN(auto stmt,
                        db.Prepare("SELECT version, content, content_sha256 FROM dictionaries "
                                   "ORDER BY id"));
    for (;;) {
      auto row = stmt->Step();
      if (!row.ok()) {
        problems.push_back("dictionaries: " + row.status().ToString());
        break;
      }
      if (!*row) break;
      if (Sha256Hex(stmt->ColumnBlob(1)) != stmt->ColumnText(2)) {
        problems.push_back("dictionary " + stmt->ColumnText(0) +
                           ": content does not match its sha256");
      }
    }
  }
  {
    RC_ASSIGN_OR_RETURN(auto stmt,
                        db.Prepare("SELECT robot_id, session_id, recorded, recorded_sha256 "
                                   "FROM training_sessions ORDER BY received_unix_ms, session_id"));
    for (;;) {
      auto row = stmt->Step();
      if (!row.ok()) {
        problems.push_back("training_sessions: " + row.status().ToString());
        break;
      }
      if (!*row) break;
      if (Sha256Hex(stmt->ColumnBlob(2)) != stmt->ColumnText(3)) {
        problems.push_back("training session '" + stmt->ColumnText(1) + "' of robot '" +
                           stmt->ColumnText(0) + "': recorded bytes do not match their sha256");
      }
    }
  }
  return problems;
}

}  // namespace roomcat::storage
