#ifndef ROOMCAT_TESTS_TESTING_PROCEDURAL_ROOMS_H_
#define ROOMCAT_TESTS_TESTING_PROCEDURAL_ROOMS_H_

// A small procedural dataset (generated flats and images, no ../shared)
// built and loaded in one call: the training fixture of the trainer, session
// and service tests and benchmarks.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "core/categorize/trainer.h"
#include "core/common/status.h"
#include "core/sim/dataset.h"

namespace roomcat::testing {

struct ProceduralRooms {
  uint64_t seed = 7;
  int rooms_per_category = 2;
  int min_images = 1;  // generated images per room, in [min, max]
  int max_images = 2;
  int scans_per_tour = 80;
  int threads = 0;  // 0 = hardware concurrency
};

// Builds the dataset in `dir` (absent or empty) and loads every room, in the
// dataset's order (sorted by category).
Result<std::vector<sim::DatasetRoom>> BuildProceduralRooms(const std::filesystem::path& dir,
                                                           const ProceduralRooms& spec);

// 12 procedural rooms (2 per category), one 40-scan tour each, no images,
// built in `root`/dataset: the smallest dataset the CLI commands' tests run
// end to end on. Returns the dataset folder.
Result<std::filesystem::path> BuildTinyDataset(const std::filesystem::path& root,
                                               uint64_t seed = 3);

// Rooms as training input, each labelled by its category in
// CategorySet::Default() (-1 for a label outside it, which training refuses).
// Points into `rooms`, which must outlive the result.
std::vector<categorize::TrainingRoom> TrainingRoomsOf(const std::vector<sim::DatasetRoom>& rooms);

// The same for the rooms whose index i in `rooms` satisfies pick(i), in order.
std::vector<categorize::TrainingRoom> TrainingRoomsOf(const std::vector<sim::DatasetRoom>& rooms,
                                                      const std::function<bool(std::size_t)>& pick);

}  // namespace roomcat::testing

#endif  // ROOMCAT_TESTS_TESTING_PROCEDURAL_ROOMS_H_
