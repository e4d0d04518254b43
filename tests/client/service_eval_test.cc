// `roomcat eval --experiment service` on a small generated dataset with
// images: per fold a dictionary trained as `roomcat train` trains it, a real
// roomcatd on loopback, every test room streamed through Session. The same
// dictionary run in process must give every room the same fused answer
// (issue 31: one train / predict path), and nothing is left behind.

#include "client/service_eval.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "tests/testing/procedural_rooms.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::client {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::set<std::string> ScratchFolders() {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path())) {
    const std::string name = e.path().filename().string();
    if (name.rfind("roomcat-service-eval-", 0) == 0) out.insert(name);
  }
  return out;
}

TEST(ServiceEvalTest, ThroughTheWireEqualsInProcessAndLeavesNothingBehind) {
  testing::TempDir dir;
  auto rooms = testing::BuildProceduralRooms(
      dir / "dataset", {.seed = 11, .rooms_per_category = 3, .min_images = 2, .max_images = 3,
                        .scans_per_tour = 60, .threads = 2});
  ASSERT_TRUE(rooms.ok()) << rooms.status().ToString();
  const std::set<std::string> before = ScratchFolders();
  ::testing::internal::CaptureStdout();
  const int rc = RunServiceEval({"--experiment", "service", "--dataset", (dir / "dataset").string(),
                                 "--out", (dir / "report").string(), "--folds", "flat:2",
                                 "--threads", "2", "--roomcatd", ROOMCATD_BIN});
  const std::string printed = ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << printed;
  const std::string report = Read(dir / "report" / "report.md");
  EXPECT_NE(report.find("| fused, through the wire |"), std::string::npos) << report;
  EXPECT_NE(report.find("| fused, in process |"), std::string::npos) << report;
  EXPECT_NE(report.find(": 0 of " + std::to_string(rooms->size()) + " rooms get another fused"),
            std::string::npos)
      << "the served answer must be the in-process one:\n"
      << report;
  EXPECT_NE(report.find("served as mean laser vote"), std::string::npos) << report;
  // One row per room, with its fold and both fused answers.
  const std::string tsv = Read(dir / "report" / "predictions.tsv");
  int lines = 0;
  for (char c : tsv) lines += c == '\n';
  EXPECT_EQ(lines, static_cast<int>(rooms->size()) + 1) << tsv;
  EXPECT_EQ(ScratchFolders(), before) << "every fold's store and folder is removed";
}

TEST(ServiceEvalTest, BadArgumentsAreRefusedByName) {
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunServiceEval({"--experiment", "service", "--dataset", "d", "--out", "o", "--folds",
                            "room"}),
            2);
  std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("needs flat:K"), std::string::npos) << err;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunServiceEval({"--experiment", "service", "--dataset", "d", "--out", "o",
                            "--roomcatd", "/nonexistent/roomcatd"}),
            1);
  err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("no roomcatd at '/nonexistent/roomcatd'"), std::string::npos) << err;
  EXPECT_TRUE(IsServiceExperiment({"--dataset", "x", "--experiment", "service"}));
  EXPECT_FALSE(IsServiceExperiment({"--experiment", "fusion"}));
}

}  // namespace
}  // namespace roomcat::client
