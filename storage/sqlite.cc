#include "storage/sqlite.h"

#include <sqlite3.h>

#include <mutex>

#include "core/common/logging.h"

namespace roomcat::storage {
namespace {

void SqliteLogCallback(void*, int code, const char* message) {
  // SQLITE_NOTICE / WARNING are informational (e.g. WAL recovery).
  // SQLITE_SCHEMA is logged when a prepared statement meets a schema that
  // another connection (or a migration) changed; sqlite3_step re-prepares
  // it and retries by itself, so the caller never sees it: debug only.
  const int primary = code & 0xff;
  if (primary == SQLITE_SCHEMA) {
    Logger("storage")->debug("sqlite ({}): {} (re-prepared)", code, message);
  } else if (primary == SQLITE_NOTICE || primary == SQLITE_WARNING) {
    Logger("storage")->info("sqlite ({}): {}", code, message);
  } else {
    Logger("storage")->warn("sqlite ({}): {}", code, message);
  }
}

void InstallSqliteLogOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Must precede sqlite3_initialize(); harmless if it is too late.
    sqlite3_config(SQLITE_CONFIG_LOG, &SqliteLogCallback, nullptr);
  });
}

}  // namespace

Status SqliteError(int rc, std::string_view what, std::string_view detail) {
  std::string m(what);
  m += ": ";
  m += detail;
  m += " (sqlite ";
  m += sqlite3_errstr(rc);
  m += ")";
  switch (rc & 0xff) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return UnavailableError(std::move(m));
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return DataLossError(std::move(m));
    case SQLITE_FULL:
      return ResourceExhaustedError(std::move(m));
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PERM:
      return FailedPreconditionError(std::move(m));
    case SQLITE_CONSTRAINT:
      return AlreadyExistsError(std::move(m));
    default:
      return InternalError(std::move(m));
  }
}

// ---- Statement ----

Statement::Statement(Database* db, sqlite3_stmt* stmt, std::string sql)
    : db_(db), stmt_(stmt), sql_(std::move(sql)) {}

Statement::~Statement() { db_->Recycle(std::move(sql_), stmt_); }

Status Statement::BindInt(int index, std::int64_t value) {
  const int rc = sqlite3_bind_int64(stmt_, index, value);
  return rc == SQLITE_OK ? Status::Ok() : SqliteError(rc, "bind", sql_);
}
Status Statement::BindDouble(int index, double value) {
  const int rc = sqlite3_bind_double(stmt_, index, value);
  return rc == SQLITE_OK ? Status::Ok() : SqliteError(rc, "bind", sql_);
}
Status Statement::BindText(int index, std::string_view value) {
  const int rc = sqlite3_bind_text64(stmt_, index, value.data(), value.size(), SQLITE_TRANSIENT,
                                     SQLITE_UTF8);
  return rc == SQLITE_OK ? Status::Ok() : SqliteError(rc, "bind", sql_);
}
Status Statement::BindBlob(int index, std::string_view bytes) {
  const int rc = sqlite3_bind_blob64(stmt_, index, bytes.data(), bytes.size(), SQLITE_TRANSIENT);
  return rc == SQLITE_OK ? Status::Ok() : SqliteError(rc, "bind", sql_);
}
Status Statement::BindNull(int index) {
  const int rc = sqlite3_bind_null(stmt_, index);
  return rc == SQLITE_OK ? Status::Ok() : SqliteError(rc, "bind", sql_);
}

Result<bool> Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  return SqliteError(rc, "step '" + sql_ + "'", db_->ErrorMessage());
}

Status Statement::Run() {
  for (;;) {
    RC_ASSIGN_OR_RETURN(const bool row, Step());
    if (!row) return Status::Ok();
  }
}

std::int64_t Statement::ColumnInt(int col) const { return sqlite3_column_int64(stmt_, col); }
double Statement::ColumnDouble(int col) const { return sqlite3_column_double(stmt_, col); }
std::string Statement::ColumnText(int col) const {
  const unsigned char* t = sqlite3_column_text(stmt_, col);
  return t ? std::string(reinterpret_cast<const char*>(t),
                         static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
           : std::string();
}
std::string Statement::ColumnBlob(int col) const {
  const void* b = sqlite3_column_blob(stmt_, col);
  return b ? std::string(static_cast<const char*>(b),
                         static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
           : std::string();
}
bool Statement::ColumnIsNull(int col) const {
  return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
}
void Statement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

// ---- Transaction ----

Transaction::Transaction(Transaction&& other) noexcept : db_(other.db_), done_(other.done_) {
  other.done_ = true;
}

Transaction::~Transaction() {
  if (!done_) {
    const Status s = db_->Execute("ROLLBACK");
    if (!s.ok()) Logger("storage")->error("rollback failed: {}", s.ToString());
  }
}

Status Transaction::Commit() {
  if (done_) return FailedPreconditionError("transaction already finished");
  RC_RETURN_IF_ERROR(db_->Execute("COMMIT"));
  done_ = true;
  return Status::Ok();
}

// ---- Database ----

Result<std::unique_ptr<Database>> Database::Open(const std::filesystem::path& path,
                                                 const DatabaseOptions& options) {
  InstallSqliteLogOnce();
  int flags = SQLITE_OPEN_FULLMUTEX;
  if (options.read_only) {
    flags |= SQLITE_OPEN_READONLY;
  } else {
    flags |= SQLITE_OPEN_READWRITE;
    if (options.create_if_missing) flags |= SQLITE_OPEN_CREATE;
  }
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  if (rc != SQLITE_OK) {
    std::string detail = raw ? sqlite3_errmsg(raw) : "out of memory";
    sqlite3_close_v2(raw);
    return SqliteError(rc, "open database " + path.string(), detail);
  }
  sqlite3_extended_result_codes(raw, 1);
  std::unique_ptr<Database> db(new Database(raw, path));
  sqlite3_busy_timeout(raw, options.busy_timeout_ms);
  // A file that is not a database fails here, not later.
  RC_RETURN_IF_ERROR(db->Execute("PRAGMA foreign_keys=ON")
                         .WithContext("open database " + path.string()));
  if (auto probe = db->Execute("SELECT count(*) FROM sqlite_master"); !probe.ok()) {
    return probe.WithContext("open database " + path.string());
  }
  if (options.wal && !options.read_only) {
    RC_RETURN_IF_ERROR(db->Execute("PRAGMA journal_mode=WAL"));
    RC_RETURN_IF_ERROR(db->Execute("PRAGMA synchronous=NORMAL"));
  }
  return db;
}

Database::~Database() {
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    for (auto& [sql, stmt] : cache_) sqlite3_finalize(stmt);
    cache_.clear();
  }
  sqlite3_close_v2(db_);
}

Status Database::Execute(std::string_view sql) {
  char* err = nullptr;
  const std::string s(sql);
  const int rc = sqlite3_exec(db_, s.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string detail = err ? err : ErrorMessage();
    sqlite3_free(err);
    return SqliteError(rc, "execute '" + s + "'", detail);
  }
  return Status::Ok();
}

Result<std::unique_ptr<Statement>> Database::Prepare(std::string_view sql) {
  std::string key(sql);
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    auto it = cache_.find(key);
    if (it != cache_.end()) {
      sqlite3_stmt* stmt = it->second;
      cache_.erase(it);
      return std::unique_ptr<Statement>(new Statement(this, stmt, std::move(key)));
    }
  }
  sqlite3_stmt* stmt = nullptr;
  const int rc = sqlite3_prepare_v3(db_, key.data(), static_cast<int>(key.size()),
                                    SQLITE_PREPARE_PERSISTENT, &stmt, nullptr);
  if (rc != SQLITE_OK) return SqliteError(rc, "prepare '" + key + "'", ErrorMessage());
  return std::unique_ptr<Statement>(new Statement(this, stmt, std::move(key)));
}

void Database::Recycle(std::string sql, sqlite3_stmt* stmt) {
  sqlite3_reset(stmt);
  sqlite3_clear_bindings(stmt);
  std::lock_guard<std::mutex> lock(cache_mutex_);
  cache_.emplace(std::move(sql), stmt);
}

Result<Transaction> Database::BeginImmediate() {
  RC_RETURN_IF_ERROR(Execute("BEGIN IMMEDIATE"));
  return Transaction(this);
}

std::int64_t Database::LastInsertRowId() const { return sqlite3_last_insert_rowid(db_); }
int Database::Changes() const { return sqlite3_changes(db_); }
std::string Database::ErrorMessage() const { return sqlite3_errmsg(db_); }

}  // namespace roomcat::storage
