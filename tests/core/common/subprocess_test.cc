#include "core/common/subprocess.h"

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "tests/testing/temp_dir.h"

namespace roomcat {
namespace {

TEST(SubprocessTest, ReadsStdoutLinesAndTheExitCode) {
  auto child = ChildProcess::Start({"/bin/sh", "-c", "echo first; echo second; exit 3"});
  ASSERT_TRUE(child.ok()) << child.status().ToString();
  EXPECT_EQ((*child)->ReadLine(10), "first");
  EXPECT_EQ((*child)->ReadLine(10), "second");
  EXPECT_EQ((*child)->ReadLine(10), std::nullopt) << "end of output";
  EXPECT_EQ((*child)->Wait(10), 3);
  EXPECT_EQ((*child)->Wait(10), 3) << "the code stays known once reaped";
  EXPECT_FALSE((*child)->Running());
}

TEST(SubprocessTest, RunningReapsAnExitedChildSoItIsNeverSignalledAgain) {
  auto child = ChildProcess::Start({"/bin/sh", "-c", "exit 7"});
  ASSERT_TRUE(child.ok());
  for (int i = 0; i < 1000 && (*child)->Running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE((*child)->Running());
  EXPECT_EQ((*child)->pid(), -1) << "reaped: its pid may belong to another process now";
  (*child)->Signal(SIGKILL);  // a no-op, not a signal to a recycled pid
  EXPECT_EQ((*child)->Wait(1), 7);
}

TEST(SubprocessTest, StopsALongRunningChildAndSendsStderrToAFile) {
  testing::TempDir dir;
  const std::string log = (dir / "err.log").string();
  auto child = ChildProcess::Start({"/bin/sh", "-c", "echo oops >&2; echo ready; exec sleep 60"},
                                   {.stderr_path = log});
  ASSERT_TRUE(child.ok());
  // "ready" comes after the stderr line, so that line is written by now.
  EXPECT_EQ((*child)->ReadLine(10), "ready");
  EXPECT_TRUE((*child)->Running());
  EXPECT_EQ((*child)->Stop(10), -1) << "ended by SIGTERM, not an exit code";
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "oops\n");
}

TEST(SubprocessTest, RunProcessCapturesBothOutputsAndAMissingProgramExits127) {
  auto r = RunProcess({"/bin/sh", "-c", "echo out; echo err >&2; exit 2"});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->out, "out\n");
  EXPECT_EQ(r->err, "err\n");
  EXPECT_EQ(r->exit_code, 2);
  auto missing = RunProcess({"/nonexistent/program"});
  ASSERT_TRUE(missing.ok());
  EXPECT_EQ(missing->exit_code, 127);
  EXPECT_EQ(RunProcess({}).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace roomcat
