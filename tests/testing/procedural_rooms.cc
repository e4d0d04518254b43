#include "tests/testing/procedural_rooms.h"

#include "core/common/categories.h"
#include "core/sim/dataset_builder.h"

namespace roomcat::testing {

Result<std::filesystem::path> BuildTinyDataset(const std::filesystem::path& root,
                                               uint64_t seed) {
  sim::DatasetBuildOptions o;
  o.preset = "procedural";
  o.seed = seed;
  o.out = root / "dataset";
  o.images = "none";
  o.rooms_per_category = 2;
  o.threads = 1;
  o.simulation.min_tours = o.simulation.max_tours = 1;
  o.simulation.tour.scans_per_tour = 40;
  RC_RETURN_IF_ERROR(sim::BuildDataset(o).status());
  return o.out;
}

Result<std::vector<sim::DatasetRoom>> BuildProceduralRooms(const std::filesystem::path& dir,
                                                           const ProceduralRooms& spec) {
  sim::DatasetBuildOptions build;
  build.preset = "procedural";
  build.seed = spec.seed;
  build.out = dir;
  build.images = "generated";
  build.rooms_per_category = spec.rooms_per_category;
  build.min_images = spec.min_images;
  build.max_images = spec.max_images;
  build.threads = spec.threads;
  build.simulation.tour.scans_per_tour = spec.scans_per_tour;
  RC_RETURN_IF_ERROR(sim::BuildDataset(build).status());
  RC_ASSIGN_OR_RETURN(sim::Dataset dataset, sim::LoadDataset(dir));
  std::vector<sim::DatasetRoom> rooms;
  for (const auto& d : dataset.room_dirs) {
    RC_ASSIGN_OR_RETURN(sim::DatasetRoom room, sim::LoadRoom(d));
    rooms.push_back(std::move(room));
  }
  return rooms;
}

std::vector<categorize::TrainingRoom> TrainingRoomsOf(const std::vector<sim::DatasetRoom>& rooms) {
  return TrainingRoomsOf(rooms, [](std::size_t) { return true; });
}

std::vector<categorize::TrainingRoom> TrainingRoomsOf(const std::vector<sim::DatasetRoom>& rooms,
                                                      const std::function<bool(std::size_t)>& pick) {
  std::vector<categorize::TrainingRoom> out;
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    if (!pick(i)) continue;
    const auto& r = rooms[i];
    const auto c = CategorySet::Default().Find(r.metadata.category());
    out.push_back({&r.session, c.ok() ? *c : CategoryId{-1}});  // -1: TrainModel refuses it
  }
  return out;
}

}  // namespace roomcat::testing
