#ifndef ROOMCAT_STORAGE_STORE_LOCK_H_
#define ROOMCAT_STORAGE_STORE_LOCK_H_

// One store, one server (SPEC §12): an exclusive flock(2) on a lock file
// beside the database ("<db>.lock", next to SQLite's own -wal and -shm).
// The kernel drops the lock when its descriptor closes, so a dead holder
// (even after kill -9) never leaves a stale lock; the file's content (the
// holder's pid) is only informative. A separate file rather than the
// database itself: SQLite takes POSIX fcntl locks on the database and
// closing any descriptor of a file drops those, so we never open it twice.

#include <filesystem>
#include <memory>

#include "core/common/status.h"

namespace roomcat::storage {

class StoreLock {
 public:
  // Takes the lock for `database_path` without waiting. FAILED_PRECONDITION
  // naming the holder's pid when another process (or another StoreLock in
  // this one) holds it; FAILED_PRECONDITION when the lock file cannot be
  // created.
  static Result<std::unique_ptr<StoreLock>> Acquire(const std::filesystem::path& database_path);
  ~StoreLock();
  StoreLock(const StoreLock&) = delete;
  StoreLock& operator=(const StoreLock&) = delete;

  const std::filesystem::path& path() const { return path_; }

  // The lock file's path for a database path: canonical where possible, so
  // two spellings of one database (a symlink, "./x.db") share one lock.
  static std::filesystem::path LockPathFor(const std::filesystem::path& database_path);

 private:
  StoreLock(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
  int fd_;
  std::filesystem::path path_;
};

}  // namespace roomcat::storage

#endif  // ROOMCAT_STORAGE_STORE_LOCK_H_
