#ifndef ROOMCAT_TESTS_TESTING_SUBPROCESS_H_
#define ROOMCAT_TESTS_TESTING_SUBPROCESS_H_

// Running the project's own binaries from tests (CLI, roomcatd): the
// core/common/subprocess.h child processes, with a test's failure handling
// (a process that cannot be started throws, which fails the test).

#include <sys/types.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/subprocess.h"

namespace roomcat::testing {

using ::roomcat::ProcessResult;

// Runs `argv` to completion (killed after `timeout_s`), capturing output.
ProcessResult RunProcess(const std::vector<std::string>& argv, double timeout_s = 60);

// A child process whose stdout is read line by line (e.g. roomcatd's
// "listening on" line). Killed (SIGKILL) on destruction if still running.
class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& argv);

  std::optional<std::string> ReadLine(double timeout_s) { return child_->ReadLine(timeout_s); }
  void Signal(int sig) { child_->Signal(sig); }
  int Wait(double timeout_s) { return child_->Wait(timeout_s); }
  pid_t pid() const { return child_->pid(); }

 private:
  std::unique_ptr<::roomcat::ChildProcess> child_;
};

}  // namespace roomcat::testing

#endif  // ROOMCAT_TESTS_TESTING_SUBPROCESS_H_
