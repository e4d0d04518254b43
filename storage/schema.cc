#include "storage/schema.h"

namespace roomcat::storage {
namespace {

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
};

}  // namespace

std::span<const Migration> RoomcatMigrations() { return kMigrations; }
int RoomcatCompatibleVersion() { return 1; }

Result<std::unique_ptr<Database>> OpenRoomcatDatabase(const std::filesystem::path& path,
                                                       const DatabaseOptions& options) {
  RC_ASSIGN_OR_RETURN(auto db, Database::Open(path, options));
  RC_RETURN_IF_ERROR(Migrate(*db, kAppId, RoomcatMigrations(), RoomcatCompatibleVersion()));
  return db;
}

}  // namespace roomcat::storage
