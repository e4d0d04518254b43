#include "tests/testing/subprocess.h"

#include <stdexcept>

namespace roomcat::testing {

ProcessResult RunProcess(const std::vector<std::string>& argv, double timeout_s) {
  auto result = ::roomcat::RunProcess(argv, timeout_s);
  if (!result.ok()) throw std::runtime_error(result.status().ToString());
  return std::move(*result);
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv) {
  auto child = ::roomcat::ChildProcess::Start(argv);
  if (!child.ok()) throw std::runtime_error(child.status().ToString());
  child_ = std::move(*child);
}

}  // namespace roomcat::testing
