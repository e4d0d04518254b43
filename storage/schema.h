#ifndef ROOMCAT_STORAGE_SCHEMA_H_
#define ROOMCAT_STORAGE_SCHEMA_H_

// roomcat's own database schema, as numbered migrations (SPEC §12).

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "storage/migrations.h"
#include "storage/sqlite.h"

namespace roomcat::storage {

inline constexpr std::string_view kAppId = "roomcat";

std::span<const Migration> RoomcatMigrations();
// The oldest schema version whose code can read the current schema.
int RoomcatCompatibleVersion();

// Opens (creating if needed) a roomcat store and migrates it to the latest
// schema; refuses databases newer than this build or not roomcat's.
Result<std::unique_ptr<Database>> OpenRoomcatDatabase(const std::filesystem::path& path,
                                                       const DatabaseOptions& options = {});

// A bounded check at start (SPEC §12): PRAGMA quick_check, stopping after
// `max_errors` findings. DATA_LOSS naming them when the store is corrupt.
Status QuickCheckStore(Database& db, int max_errors = 10);

// `roomcatd --check-store`: the full PRAGMA integrity_check, then every
// dictionary's and training session's sha256. One line per problem found;
// empty when the store is sound.
Result<std::vector<std::string>> CheckStore(Database& db);

}  // namespace roomcat::storage

#endif  // ROOMCAT_STORAGE_SCHEMA_H_
