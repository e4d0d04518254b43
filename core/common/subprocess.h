#ifndef ROOMCAT_CORE_COMMON_SUBPROCESS_H_
#define ROOMCAT_CORE_COMMON_SUBPROCESS_H_

// The project's own programs run as child processes (roomcatd under the
// service experiment, the CLI and roomcatd under tests): spawned with execv,
// stdout read line by line, stopped with SIGTERM and, after a grace period,
// SIGKILL.

#include <sys/types.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"

namespace roomcat {

struct SpawnOptions {
  // Where the child's stderr goes: a file (appended to), or the parent's
  // stderr when empty.
  std::string stderr_path;
};

class ChildProcess {
 public:
  // argv[0] is the program's path. INTERNAL when pipe or fork fails; a
  // program that cannot be executed exits 127.
  static Result<std::unique_ptr<ChildProcess>> Start(const std::vector<std::string>& argv,
                                                     const SpawnOptions& options = {});
  // Killed (SIGKILL) if still running.
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // The next stdout line, or nullopt on EOF or after `timeout_s`.
  std::optional<std::string> ReadLine(double timeout_s);
  void Signal(int sig);
  // True while the child has not exited.
  bool Running() const;
  // Waits for exit; the exit code, or -1 if killed by a signal or still
  // running after `timeout_s` (then it is killed).
  int Wait(double timeout_s);
  // SIGTERM, then SIGKILL after `grace_s`; the exit code as Wait gives it.
  int Stop(double grace_s);
  pid_t pid() const { return pid_; }

 private:
  ChildProcess() = default;
  // -1 once the child has been reaped (by Running or Wait), so that no
  // signal can reach another process that got its pid.
  mutable pid_t pid_ = -1;
  mutable int exit_code_ = -1;  // set when reaped
  int stdout_fd_ = -1;
  std::string buffer_;
};

struct ProcessResult {
  int exit_code = -1;  // -1 when killed by a signal or timed out
  std::string out;
  std::string err;
};

// Runs `argv` to completion (killed after `timeout_s`), capturing both
// outputs. INTERNAL when pipe or fork fails.
Result<ProcessResult> RunProcess(const std::vector<std::string>& argv, double timeout_s = 60);

}  // namespace roomcat

#endif  // ROOMCAT_CORE_COMMON_SUBPROCESS_H_
