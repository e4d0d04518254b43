#ifndef ROOMCAT_CORE_SIM_DATASET_BUILDER_H_
#define ROOMCAT_CORE_SIM_DATASET_BUILDER_H_

// Builds a dataset preset (SPEC §3, §11):
//   procedural  seeded generated flats (no ../shared needed)
//   dr-like     123 rooms from r2v plans: 21 LR, 6 CO, 35 BA, 21 KI, 28 BE, 12
//   WC large       >= 100 rooms per category from r2v plans
// Same options and seed → byte-identical files.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/common/categories.h"
#include "core/common/status.h"
#include "core/sim/floor_plan.h"
#include "core/sim/procedural.h"
#include "core/sim/room_extraction.h"
#include "core/sim/room_simulator.h"
#include "roomcat/v1/dataset.pb.h"

namespace roomcat::sim {

struct DatasetBuildOptions {
  std::string preset = "procedural";  // procedural | dr-like | large
  uint64_t seed = 1;
  std::filesystem::path out;        // must not exist, or be an empty folder
  std::filesystem::path plans_dir;  // r2v plans (dr-like, large)
  // "auto": Places365 when images_dir exists, else generated; or
  // "places365", "generated", "none".
  std::string images = "auto";
  std::filesystem::path images_dir;  // Places365 root (train/, eval/)
  std::vector<std::string> image_splits = {"train", "eval"};
  // Rooms per category; 0 = the preset's counts. Overrides the preset.
  int rooms_per_category = 0;
  int large_rooms_per_category = 100;  // the large preset's count
  int min_images =
      10;  // photos per room drawn in [min, max], fewer when the pool is short
  int max_images = 50;
  int threads = 0;                   // 0 = hardware concurrency
  int max_procedural_flats = 10000;  // give up when quotas cannot be met
  RoomSimulationOptions simulation;
  // × every σ of simulation.odometry (`--odometry-noise-scale`): drift as a
  // level, recorded in the manifest's `sensor`.
  double odometry_noise_scale = 1.0;
  RoomExtractionOptions extraction;
  R2vOptions r2v;
  ProceduralFlatOptions procedural;

  Status Validate() const;
};

// The manifest's `sensor` block for these options (DATASET.md "Sensors").
v1::DatasetSensor SensorOf(const DatasetBuildOptions& options);

// The preset's rooms per category (Default() order), before rooms_per_category.
Result<std::vector<int>> PresetQuota(const DatasetBuildOptions& options);

// progress(done, total) is called from the building threads, serialized.
Result<v1::DatasetManifest> BuildDataset(
    const DatasetBuildOptions& options,
    const std::function<void(int done, int total)>& progress = nullptr);

// Per-category room statistics over all plans in a folder (the importer's
// report): usable rooms and their areas; ambiguous and sliver regions.
struct PlanSurvey {
  int plans = 0;
  int failed_plans = 0;       // unparsable or without doors
  int ambiguous_regions = 0;  // two category labels (e.g. open-plan LR+KI)
  int sliver_regions = 0;     // < min_room_area_m2
  int outside_labels = 0;     // labels outside the flat (leaky walls)
  std::map<std::string, std::vector<double>>
      areas;                            // category → usable room areas
  std::vector<double> flat_bbox_areas;  // per plan
  std::vector<std::string> errors;      // first few failures
};
Result<PlanSurvey> SurveyPlans(const std::filesystem::path& plans_dir,
                               const RoomExtractionOptions& extraction = {},
                               const R2vOptions& r2v = {});

}  // namespace roomcat::sim

#endif  // ROOMCAT_CORE_SIM_DATASET_BUILDER_H_
