// `roomcat train` in process on a tiny generated dataset: the fusion weight
// given with --laser-weight is the one stored in the written dictionary, and
// a bad weight is refused by name before the dataset is read.

#include "client/model_commands.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "roomcat/v1/dictionary.pb.h"
#include "tests/testing/procedural_rooms.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::client {
namespace {

namespace fs = std::filesystem;

v1::Dictionary ReadDictionary(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  v1::Dictionary d;
  EXPECT_TRUE(d.ParseFromString(bytes.str())) << p;
  return d;
}

TEST(TrainCommandTest, LaserWeightIsTheOneStoredInTheDictionary) {
  testing::TempDir dir;
  auto built = testing::BuildTinyDataset(dir.path());
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  const fs::path data = *built;
  const fs::path out = dir.path() / "dict.pb";
  ::testing::internal::CaptureStdout();
  const int rc = RunTrain({"--dataset", data.string(), "--out", out.string(), "--threads", "1",
                           "--laser-weight", "0.4"});
  const std::string printed = ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << printed;
  EXPECT_DOUBLE_EQ(ReadDictionary(out).laser_weight(), 0.4);
  EXPECT_NE(printed.find("fusion: laser weight 0.4, vision weight 0.6"), std::string::npos)
      << printed;
}

TEST(TrainCommandTest, ABadLaserWeightIsRefusedByNameBeforeTheDatasetIsRead) {
  for (const std::string w : {"1.5", "-0.1", "nan", "inf", "0.5x", ""}) {
    ::testing::internal::CaptureStderr();
    const int rc = RunTrain({"--dataset", "/nonexistent", "--out", "m.pb", "--laser-weight", w});
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(rc, 2) << w << ": " << err;
    EXPECT_NE(err.find("--laser-weight " + w + ": the fusion weight must be a number in [0, 1]"),
              std::string::npos)
        << w << ": " << err;
    EXPECT_FALSE(fs::exists("m.pb"));
  }
  // No value at all is a usage error naming the flag.
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunTrain({"--dataset", "/nonexistent", "--out", "m.pb", "--laser-weight"}), 2);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("bad argument '--laser-weight'"),
            std::string::npos);
}

}  // namespace
}  // namespace roomcat::client
