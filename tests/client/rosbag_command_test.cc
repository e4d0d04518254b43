// `roomcat dataset import-rosbag` / `export-rosbag` as a user runs them, and
// the real bags of ../shared/data/rosbags (made by others; the test skips
// when absent) imported and categorized by a real roomcatd on loopback.
// Their labels are unknown: the test checks that each room gets an answer
// with a laser vote (at least one LMVG), not which category.

#include <signal.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <set>

#include "tests/testing/procedural_rooms.h"
#include "tests/testing/shared_data.h"
#include "tests/testing/subprocess.h"
#include "tests/testing/temp_dir.h"

namespace roomcat {
namespace {

namespace fs = std::filesystem;
using ::roomcat::testing::ChildProcess;
using ::roomcat::testing::RunProcess;
using ::roomcat::testing::TempDir;

std::vector<fs::path> Sorted(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// The only room folder of an imported dataset.
fs::path OnlyRoom(const fs::path& dataset) {
  const auto rooms = Sorted(dataset / "rooms");
  EXPECT_EQ(rooms.size(), 1u) << dataset;
  return rooms.empty() ? fs::path() : rooms[0];
}

fs::path MadeDir(const fs::path& dir) {
  fs::create_directories(dir);
  return dir;
}

// A roomcatd on loopback serving a dictionary trained on a tiny procedural
// dataset in `dir`.
class Server {
 public:
  explicit Server(const fs::path& dir)
      : process_({ROOMCATD_BIN, "--listen", "127.0.0.1:0", "--db",
                  (MadeDir(dir) / "roomcat.db").string()}) {
    auto tiny = testing::BuildTinyDataset(dir / "train");
    EXPECT_TRUE(tiny.ok()) << tiny.status().ToString();
    const fs::path dict = dir / "dict.pb";
    auto train = RunProcess({ROOMCAT_BIN, "train", "--dataset", tiny->string(), "--out",
                             dict.string(), "--threads", "1"},
                            600);
    EXPECT_EQ(train.exit_code, 0) << train.err;
    auto line = process_.ReadLine(60);
    EXPECT_TRUE(line.has_value()) << "roomcatd printed nothing";
    const std::string prefix = "roomcatd listening on ";
    EXPECT_EQ(line.value_or("").rfind(prefix, 0), 0u) << line.value_or("");
    address_ = line.value_or("").substr(prefix.size());
    auto imported = Run({"dict", "import", dict.string()});
    EXPECT_EQ(imported.exit_code, 0) << imported.err;
    std::smatch m;
    EXPECT_TRUE(std::regex_search(imported.out, m, std::regex("imported as (\\S+)")))
        << imported.out;
    EXPECT_EQ(Run({"dict", "activate", m[1].str()}).exit_code, 0);
  }
  ~Server() {
    process_.Signal(SIGTERM);
    EXPECT_EQ(process_.Wait(60), 0);
  }
  testing::ProcessResult Run(std::vector<std::string> args) {
    args.insert(args.begin(), {ROOMCAT_BIN, "--server", address_, "--deadline", "600"});
    return RunProcess(args, 900);
  }

 private:
  ChildProcess process_;
  std::string address_;
};

// The answer columns of a labelled room's `roomcat categorize` row (fused,
// laser | vision distributions, counts), without the room id and truth.
std::string AnswerOf(const std::string& out, const std::string& id) {
  std::smatch row;
  if (!std::regex_search(out, row, std::regex(id + "\\s+\\S+\\s+(.*)"))) return "";
  return row[1].str();
}

TEST(RosbagCommandTest, ExportThenImportThroughTheCli) {
  TempDir dir;
  auto dataset = testing::BuildTinyDataset(dir.path());
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  const fs::path room = Sorted(*dataset / "rooms").at(0);
  for (const std::string format : {"ros2", "ros1"}) {
    const fs::path bag = dir / ("room-" + format + (format == "ros1" ? ".bag" : ""));
    auto e = RunProcess({ROOMCAT_BIN, "dataset", "export-rosbag", room.string(), "--out",
                         bag.string(), "--format", format});
    ASSERT_EQ(e.exit_code, 0) << e.err;
    const fs::path out = dir / ("imported-" + format);
    auto i = RunProcess({ROOMCAT_BIN, "dataset", "import-rosbag", "--label", "kitchen",
                         bag.string(), "--out", out.string()});
    ASSERT_EQ(i.exit_code, 0) << i.err;
    EXPECT_NE(i.out.find("40 scans of 682 beams"), std::string::npos) << i.out;
    auto stats = RunProcess({ROOMCAT_BIN, "dataset", "stats", out.string()});
    EXPECT_EQ(stats.exit_code, 0) << stats.err;
    EXPECT_NE(stats.out.find("kitchen"), std::string::npos) << stats.out;
  }
  // The round trip gives the same categorization (same dictionary).
  {
    Server server(dir / "server");
    const std::string id = room.filename().string();
    const std::string bag_id_ros2 = "room-ros2", bag_id_ros1 = "room-ros1";
    auto answer = server.Run({"categorize", room.string(),
                              (dir / "imported-ros2" / "rooms" / bag_id_ros2).string(),
                              (dir / "imported-ros1" / "rooms" / bag_id_ros1).string()});
    ASSERT_EQ(answer.exit_code, 0) << answer.err;
    const std::string original = AnswerOf(answer.out, id);
    ASSERT_FALSE(original.empty()) << answer.out;
    EXPECT_EQ(AnswerOf(answer.out, bag_id_ros2), original) << answer.out;
    EXPECT_EQ(AnswerOf(answer.out, bag_id_ros1), original) << answer.out;
  }
  // One bag, two time ranges, two labels: two rooms of one flat.
  {
    const std::string bag = (dir / "room-ros2").string();
    auto two = RunProcess({ROOMCAT_BIN, "dataset", "import-rosbag", "--label", "corridor", "--to",
                           "1.5", bag, "--label", "toilet", "--from", "1.6", "--to", "end", bag,
                           "--out", (dir / "two").string()});
    ASSERT_EQ(two.exit_code, 0) << two.err;
    EXPECT_NE(two.out.find("room room-ros2: "), std::string::npos) << two.out;
    EXPECT_NE(two.out.find("room room-ros2-2: "), std::string::npos) << two.out;
    std::smatch a, b;
    ASSERT_TRUE(std::regex_search(two.out, a, std::regex("room-ros2: (\\d+) scans")));
    ASSERT_TRUE(std::regex_search(two.out, b, std::regex("room-ros2-2: (\\d+) scans")));
    EXPECT_EQ(std::stoi(a[1].str()) + std::stoi(b[1].str()), 40) << two.out;
    auto stats = RunProcess({ROOMCAT_BIN, "dataset", "stats", (dir / "two").string()});
    EXPECT_NE(stats.out.find("corridor"), std::string::npos) << stats.out;
    EXPECT_NE(stats.out.find("toilet"), std::string::npos) << stats.out;
  }
  // A second export over an existing bag, an import over a full folder.
  auto again = RunProcess({ROOMCAT_BIN, "dataset", "export-rosbag", room.string(), "--out",
                           (dir / "room-ros2").string()});
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("exists"), std::string::npos) << again.err;
  auto missing = RunProcess({ROOMCAT_BIN, "dataset", "import-rosbag", (dir / "room-ros2").string(),
                             "--scan-topic", "/base_scan", "--out", (dir / "x").string()});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("no scan topic /base_scan"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir / "x")) << "nothing half-written";
  for (const auto& e : Sorted(dir.path())) {
    EXPECT_EQ(e.filename().string().find(".importing-"), std::string::npos) << e;
    EXPECT_EQ(e.filename().string().find(".exporting-"), std::string::npos) << e;
  }
}

TEST(RosbagCommandTest, EveryRealBagImportsAndRoomcatdAnswersEachRoom) {
  ROOMCAT_REQUIRE_SHARED_DATA(bags, "rosbags");
  TempDir dir;
  std::vector<fs::path> inputs = Sorted(bags / "ros1");
  for (const auto& p : Sorted(bags / "ros2")) inputs.push_back(p);
  ASSERT_FALSE(inputs.empty());
  std::vector<fs::path> rooms;
  for (const auto& bag : inputs) {
    const fs::path out = dir / "imported" / bag.filename();
    fs::create_directories(out.parent_path());
    auto r = RunProcess({ROOMCAT_BIN, "dataset", "import-rosbag", bag.string(), "--out",
                         out.string()},
                        120);
    std::printf("%s: exit %d\n%s%s", bag.filename().c_str(), r.exit_code, r.out.c_str(),
                r.err.c_str());
    if (bag.filename().string().find("v1.2") != std::string::npos) {
      // The legacy format: refused, naming it.
      EXPECT_EQ(r.exit_code, 1);
      EXPECT_NE(r.err.find("format V1.2"), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(out));
      continue;
    }
    ASSERT_EQ(r.exit_code, 0) << bag << "\n" << r.err;
    rooms.push_back(OnlyRoom(out));
  }

  Server server(dir / "server");
  std::vector<std::string> args = {"categorize"};
  for (const auto& r : rooms) args.push_back(r.string());
  auto answer = server.Run(args);
  std::printf("%s%s", answer.out.c_str(), answer.err.c_str());
  ASSERT_EQ(answer.exit_code, 0) << answer.err;
  for (const auto& r : rooms) {
    const std::string id = r.filename().string();
    std::smatch row;
    ASSERT_TRUE(std::regex_search(answer.out, row,
                                  std::regex(id + "\\s.*\\((\\d+) LMVGs, (\\d+) images")))
        << id << " has no answer:\n"
        << answer.out;
    EXPECT_GT(std::stoi(row[1].str()), 0) << id << ": no laser vote (no LMVG)";
  }
}

}  // namespace
}  // namespace roomcat
