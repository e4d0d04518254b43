// The evaluation's feature caches are keyed by what they were computed
// from: a dataset rebuilt with the same room ids but other data must not
// reuse a cache (issue 31: "a stale cache must be recomputed or refused").

#include "core/eval/features.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/lmvg/lmvg_proto.h"
#include "core/sim/dataset.h"
#include "tests/testing/procedural_rooms.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::eval {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> RoomDirs(const fs::path& dataset) {
  auto d = sim::LoadDataset(dataset);
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  return d.ok() ? d->room_dirs : std::vector<fs::path>{};
}

std::string Serialized(const LaserFeatures& f) {
  std::string out;
  for (const auto& room : f.rooms) {
    for (const auto& g : room) out += lmvg::ToProto(g).SerializeAsString();
    out += "|";
  }
  return out;
}

TEST(FeaturesCacheTest, ARebuiltDatasetWithTheSameRoomIdsDoesNotReuseTheCache) {
  roomcat::testing::TempDir dir;
  const fs::path cache = dir / "laser.bin";
  ThreadPool pool({.num_threads = 2});
  LaserFeatureOptions options;
  options.pipeline.local_map.scans_per_map = 40;

  auto first_data = roomcat::testing::BuildTinyDataset(dir / "a", 1);
  ASSERT_TRUE(first_data.ok()) << first_data.status().ToString();
  auto first = LoadOrBuildLaserFeatures(RoomDirs(*first_data), options, cache, &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  ASSERT_TRUE(fs::exists(cache));

  // The same folder, the same room ids, other scans (another seed).
  fs::remove_all(dir / "a");
  auto second_data = roomcat::testing::BuildTinyDataset(dir / "a", 2);
  ASSERT_TRUE(second_data.ok()) << second_data.status().ToString();
  const auto dirs = RoomDirs(*second_data);
  auto cached = LoadOrBuildLaserFeatures(dirs, options, cache, &pool);
  auto fresh = LoadOrBuildLaserFeatures(dirs, options, "", &pool);
  ASSERT_TRUE(cached.ok() && fresh.ok());
  EXPECT_NE(Serialized(*first), Serialized(*fresh)) << "the two draws must differ for this test";
  EXPECT_EQ(Serialized(*cached), Serialized(*fresh)) << "the stale cache was used";
  // Unchanged data still hits the (rewritten) cache.
  auto again = LoadOrBuildLaserFeatures(dirs, options, cache, &pool);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(Serialized(*again), Serialized(*fresh));
}

}  // namespace
}  // namespace roomcat::eval
