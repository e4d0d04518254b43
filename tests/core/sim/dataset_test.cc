#include "core/sim/dataset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include "core/sim/dataset_builder.h"
#include "core/sim/render.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::sim {
namespace {

namespace fs = std::filesystem;

DatasetBuildOptions Small(const fs::path& out, uint64_t seed) {
  DatasetBuildOptions o;
  o.preset = "procedural";
  o.seed = seed;
  o.out = out;
  o.images = "generated";
  o.rooms_per_category = 1;
  o.min_images = 2;
  o.max_images = 3;
  o.simulation.tour.scans_per_tour = 20;
  o.threads = 2;
  return o;
}

std::map<std::string, std::string> Files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    out[fs::relative(e.path(), dir).string()] = std::string(
        (std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  return out;
}

TEST(DatasetTest, SameSeedGivesByteIdenticalFiles) {
  testing::TempDir dir;
  ASSERT_TRUE(BuildDataset(Small(dir / "a", 3)).ok());
  DatasetBuildOptions two_threads = Small(dir / "b", 3);
  two_threads.threads = 1;  // the thread count must not matter
  ASSERT_TRUE(BuildDataset(two_threads).ok());
  ASSERT_TRUE(BuildDataset(Small(dir / "c", 4)).ok());
  const auto a = Files(dir / "a"), b = Files(dir / "b"), c = Files(dir / "c");
  ASSERT_GT(a.size(), 6u * 4);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b.at(name))
        << name << " differs between two builds with one seed";
  }
  EXPECT_FALSE(a.at("rooms/ba-000/laser.clf.gz") ==
               c.at("rooms/ba-000/laser.clf.gz"))
      << "another seed should give another dataset";
}

TEST(DatasetTest, BuiltDatasetLoadsBackAsRoomSessions) {
  testing::TempDir dir;
  auto manifest = BuildDataset(Small(dir / "d", 9));
  ASSERT_TRUE(manifest.ok()) << manifest.status().ToString();
  auto ds = LoadDataset(dir / "d");
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  EXPECT_EQ(ds->manifest.preset(), "procedural");
  ASSERT_EQ(ds->room_dirs.size(), 6u);
  std::map<std::string, int> per_category;
  for (const auto& rd : ds->room_dirs) {
    LoadRoomOptions lo;
    lo.ground_truth = true;
    auto room = LoadRoom(rd, lo);
    ASSERT_TRUE(room.ok()) << room.status().ToString();
    ++per_category[room->metadata.category()];
    const auto& s = room->session;
    EXPECT_EQ(s.category, room->metadata.category());
    EXPECT_FALSE(s.flat_id.empty());
    const int tours = room->metadata.tours_size();
    EXPECT_GE(tours, 1);
    EXPECT_LE(tours, 3);
    EXPECT_EQ(static_cast<int>(s.scans.size()), 20 * tours);
    EXPECT_EQ(s.odometry.size(), s.scans.size());
    EXPECT_EQ(room->ground_truth.size(), s.scans.size());
    EXPECT_GE(s.images.size(), 2u);
    EXPECT_TRUE(sensor::ValidateRoomSession(s).ok())
        << sensor::ValidateRoomSession(s).ToString();
    EXPECT_EQ(s.scans[0].size(), 682);
    EXPECT_FALSE(sensor::ValidPoints(s.scans[0]).empty()) << rd;
    // Each tour's odometry starts at the origin; ground truth is the plan
    // frame.
    EXPECT_EQ(s.odometry[0].pose, (sensor::Pose2D{0, 0, 0}));
    auto picture = RenderRoom(*room);
    ASSERT_TRUE(picture.ok()) << picture.status().ToString();
    EXPECT_GT(picture->cols, 100);
  }
  for (const auto& c : CategorySet::Default().categories())
    EXPECT_EQ(per_category[c.name], 1);
}

// DATASET.md "Sensors": another laser, clustered dropouts and drift levels
// are in the data and in the manifest; the default writes no `sensor`.
TEST(DatasetTest, SensorOptionsShapeTheScansAndAreRecorded) {
  testing::TempDir dir;
  auto plain = BuildDataset(Small(dir / "plain", 9));
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_FALSE(plain->has_sensor());
  DatasetBuildOptions o = Small(dir / "lidar", 9);
  o.simulation.laser = *NamedLaserModel("lidar-360");
  o.simulation.laser.dropout_probability = 0.05;
  o.simulation.dark_segment_fraction = 0.3;
  o.odometry_noise_scale = 2.0;
  auto lidar = BuildDataset(o);
  ASSERT_TRUE(lidar.ok()) << lidar.status().ToString();
  ASSERT_TRUE(lidar->has_sensor());
  EXPECT_EQ(lidar->sensor().laser_model(), "lidar-360");
  EXPECT_EQ(lidar->sensor().beams(), 360);
  EXPECT_DOUBLE_EQ(lidar->sensor().dropout_rate(), 0.05);
  EXPECT_DOUBLE_EQ(lidar->sensor().dark_segment_fraction(), 0.3);
  EXPECT_DOUBLE_EQ(lidar->sensor().odometry_noise_scale(), 2.0);
  auto ds = LoadDataset(dir / "lidar");
  ASSERT_TRUE(ds.ok()) << ds.status().ToString();
  EXPECT_TRUE(ds->manifest.has_sensor());
  auto room = LoadRoom(ds->room_dirs[0]);
  ASSERT_TRUE(room.ok()) << room.status().ToString();
  const auto& scan = room->session.scans[0];
  EXPECT_EQ(scan.size(), 360);
  EXPECT_NEAR(scan.range_max, 12.0, 1e-3);
  long lost = 0, beams = 0;
  for (const auto& s : room->session.scans) {
    for (int i = 0; i < s.size(); ++i) lost += std::isfinite(s.ranges[static_cast<size_t>(i)]) ? 0 : 1;
    beams += s.size();
  }
  EXPECT_GT(static_cast<double>(lost) / beams, 0.05);  // random and clustered
}

TEST(DatasetTest, RefusesANonEmptyOutputFolderAndBadOptions) {
  testing::TempDir dir;
  std::ofstream(dir / "x") << "x";
  auto r = BuildDataset(Small(dir.path(), 1));
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  DatasetBuildOptions o = Small(dir / "n", 1);
  o.preset = "huge";
  EXPECT_NE(BuildDataset(o).status().message().find("unknown preset"),
            std::string::npos);
}

TEST(DatasetTest, LoadingAMissingOrDamagedDatasetFailsClearly) {
  testing::TempDir dir;
  EXPECT_EQ(LoadDataset(dir.path()).status().code(), StatusCode::kNotFound);
  std::ofstream(dir / "manifest.textproto")
      << "preset: \"x\"\nrooms { room_id: 3 ";
  auto ds = LoadDataset(dir.path());
  ASSERT_FALSE(ds.ok());
  EXPECT_NE(ds.status().message().find("manifest.textproto:"),
            std::string::npos)
      << ds.status().message();
}

}  // namespace
}  // namespace roomcat::sim
