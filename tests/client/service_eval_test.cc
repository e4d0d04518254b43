// `roomcat eval --experiment service` on a small generated dataset with
// images: per fold a dictionary trained as `roomcat train` trains it, a real
// roomcatd on loopback, every test room streamed through Session. The same
// dictionary run in process must give every room the same fused answer
// (issue 31: one train / predict path), and nothing is left behind.

#include "client/service_eval.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <cstdlib>
#include <map>
#include <optional>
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

// The experiment's scratch folders go to $TMPDIR: a folder of the test's
// own, so that other runs on the machine (another test case in parallel, a
// real experiment) are not counted.
class PrivateTmpdir {
 public:
  explicit PrivateTmpdir(const fs::path& dir) : dir_(dir) {
    fs::create_directories(dir_);
    if (const char* old = std::getenv("TMPDIR")) old_ = old;
    setenv("TMPDIR", dir_.c_str(), 1);
  }
  ~PrivateTmpdir() {
    if (old_) {
      setenv("TMPDIR", old_->c_str(), 1);
    } else {
      unsetenv("TMPDIR");
    }
  }
  // What the experiment left there.
  std::set<std::string> Left() const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.insert(e.path().filename().string());
    return out;
  }

 private:
  fs::path dir_;
  std::optional<std::string> old_;
};

TEST(ServiceEvalTest, ThroughTheWireEqualsInProcessAndLeavesNothingBehind) {
  testing::TempDir dir;
  auto rooms = testing::BuildProceduralRooms(
      dir / "dataset", {.seed = 11, .rooms_per_category = 3, .min_images = 2, .max_images = 3,
                        .scans_per_tour = 60, .threads = 2});
  ASSERT_TRUE(rooms.ok()) << rooms.status().ToString();
  const PrivateTmpdir tmp(dir / "tmp");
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
  EXPECT_EQ(tmp.Left(), std::set<std::string>()) << "every fold's store and folder is removed";
}

TEST(ServiceEvalTest, IncrementalRetrainingRunsThroughTheService) {
  testing::TempDir dir;
  auto rooms = testing::BuildProceduralRooms(
      dir / "dataset", {.seed = 12, .rooms_per_category = 4, .min_images = 1, .max_images = 2,
                        .scans_per_tour = 60, .threads = 2});
  ASSERT_TRUE(rooms.ok()) << rooms.status().ToString();
  const PrivateTmpdir tmp(dir / "tmp");
  ::testing::internal::CaptureStdout();
  const int rc = RunServiceEval({"--experiment", "service", "--dataset", (dir / "dataset").string(),
                                 "--out", (dir / "report").string(), "--folds", "flat:2",
                                 "--fold", "1", "--incremental", "2", "--threads", "2",
                                 "--roomcatd", ROOMCATD_BIN});
  const std::string printed = ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << printed;
  const std::string report = Read(dir / "report" / "report.md");
  for (const char* row : {"| batch 1, from scratch |", "| + batch 2, incremental |",
                          "| batches 1-2, from scratch |"}) {
    EXPECT_NE(report.find(row), std::string::npos) << row << "\n" << report;
  }
  // Every held-out room once per version (v1, v2, v3), all of one fold.
  const std::string tsv = Read(dir / "report" / "incremental.tsv");
  std::map<std::string, int> per_version;
  std::istringstream lines(tsv);
  std::string line;
  std::getline(lines, line);  // header
  while (std::getline(lines, line)) {
    std::istringstream cells(line);
    std::string fold, version;
    std::getline(cells, fold, '\t');
    std::getline(cells, version, '\t');
    EXPECT_EQ(fold, "0") << line;
    ++per_version[version];
  }
  ASSERT_EQ(per_version.size(), 3u) << tsv;
  EXPECT_EQ(per_version["v1"], per_version["v2"]) << tsv;
  EXPECT_EQ(per_version["v1"], per_version["v3"]) << tsv;
  EXPECT_GT(per_version["v1"], 0) << tsv;
  EXPECT_LT(per_version["v1"], static_cast<int>(rooms->size())) << "one fold's test rooms only";
  EXPECT_EQ(tmp.Left(), std::set<std::string>()) << "the fold's store and folder are removed";
}

TEST(ServiceEvalTest, ADatasetWithoutImagesRunsLaserOnlyAndSaysSo) {
  testing::TempDir dir;
  auto dataset = testing::BuildTinyDataset(dir.path());
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  ::testing::internal::CaptureStdout();
  const int rc = RunServiceEval({"--experiment", "service", "--dataset", dataset->string(), "--out",
                                 (dir / "report").string(), "--folds", "flat:2", "--threads", "2",
                                 "--roomcatd", ROOMCATD_BIN});
  const std::string printed = ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << printed;
  EXPECT_NE(printed.find("the dataset has no images: laser only"), std::string::npos) << printed;
  const std::string report = Read(dir / "report" / "report.md");
  EXPECT_NE(report.find("| laser, through the wire |"), std::string::npos) << report;
}

// A roomcatd that dies during a fold: the command fails naming the fold and
// showing the server's last log lines, and leaves no store or folder behind.
TEST(ServiceEvalTest, AServerThatDiesMidFoldFailsTheCommandByName) {
  testing::TempDir dir;
  auto dataset = testing::BuildTinyDataset(dir.path());
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  // The real roomcatd, killed -9 by its wrapper once it has logged that a
  // dictionary is active (so during the fold, before or while its rooms stream).
  const fs::path wrapper = dir / "dying-roomcatd";
  {
    std::ofstream w(wrapper);
    w << "#!/bin/bash\n"
         "db=\n"
         "for ((i = 1; i <= $#; i++)); do [ \"${!i}\" = --db ] && { j=$((i + 1)); db=${!j}; }; done\n"
         "log=\"$(dirname \"$db\")/roomcatd.log\"\n"
         "'" << ROOMCATD_BIN << "' \"$@\" &\n"
         "pid=$!\n"
         "trap 'kill $pid' TERM\n"
         "while kill -0 $pid 2>/dev/null; do\n"
         "  if grep -q ' is active' \"$log\" 2>/dev/null; then echo 'test: killing roomcatd' >&2; kill -9 $pid; break; fi\n"
         "  sleep 0.02\n"
         "done\n"
         "wait $pid\n";
  }
  fs::permissions(wrapper, fs::perms::owner_all);
  const PrivateTmpdir tmp(dir / "tmp");
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const int rc = RunServiceEval({"--experiment", "service", "--dataset", dataset->string(), "--out",
                                 (dir / "report").string(), "--folds", "flat:2", "--threads", "2",
                                 "--roomcatd", wrapper.string()});
  const std::string err = ::testing::internal::GetCapturedStderr();
  ::testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc, 1) << err;
  EXPECT_NE(err.find("fold 1/2"), std::string::npos) << err;
  EXPECT_NE(err.find("(roomcatd died)"), std::string::npos) << err;
  EXPECT_NE(err.find("last log lines of roomcatd:"), std::string::npos) << err;
  EXPECT_NE(err.find(" is active"), std::string::npos) << "the log lines are the server's: " << err;
  EXPECT_FALSE(fs::exists(dir / "report" / "report.md")) << "no report from a failed run";
  EXPECT_EQ(tmp.Left(), std::set<std::string>()) << "the fold's store and folder are removed";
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
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunServiceEval({"--experiment", "service", "--dataset", "d", "--out", "o",
                            "--incremental", "1", "--roomcatd", ROOMCATD_BIN}),
            2);
  err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--incremental 1: a number of batches >= 2"), std::string::npos) << err;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunServiceEval({"--experiment", "service", "--dataset", "d", "--out", "o", "--folds",
                            "flat:3", "--fold", "4", "--roomcatd", ROOMCATD_BIN}),
            2);
  err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--fold 4: there are only 3 folds"), std::string::npos) << err;
  EXPECT_TRUE(IsServiceExperiment({"--dataset", "x", "--experiment", "service"}));
  EXPECT_FALSE(IsServiceExperiment({"--experiment", "fusion"}));
}

}  // namespace
}  // namespace roomcat::client
