#include "storage/store_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace roomcat::storage {

std::filesystem::path StoreLock::LockPathFor(const std::filesystem::path& database_path) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::weakly_canonical(database_path, ec);
  if (ec) p = database_path;
  p += ".lock";
  return p;
}

Result<std::unique_ptr<StoreLock>> StoreLock::Acquire(const std::filesystem::path& database_path) {
  const std::filesystem::path path = LockPathFor(database_path);
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (fd < 0) {
    return FailedPreconditionError("cannot create the store lock " + path.string() + ": " +
                                   std::strerror(errno));
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    std::string holder;
    char buf[32] = {};
    const ssize_t n = ::pread(fd, buf, sizeof(buf) - 1, 0);
    if (n > 0) holder.assign(buf, static_cast<std::size_t>(n));
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    ::close(fd);
    if (err == EWOULDBLOCK) {
      return FailedPreconditionError(
          "store " + database_path.string() + " is in use by another roomcatd (pid " +
          (holder.empty() ? std::string("unknown") : holder) + ", lock " + path.string() +
          "): one store, one server");
    }
    return FailedPreconditionError("cannot lock the store " + path.string() + ": " +
                                   std::strerror(err));
  }
  // Ours now: record our pid for whoever is refused next.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds regardless; only the refusal message loses the pid.
  }
  return std::unique_ptr<StoreLock>(new StoreLock(fd, path));
}

StoreLock::~StoreLock() {
  // Closing releases the flock. The file stays: removing it would race a
  // process that opened it a moment earlier and would then lock an orphan.
  ::close(fd_);
}

}  // namespace roomcat::storage
