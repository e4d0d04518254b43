#ifndef ROOMCAT_CORE_LASER_LOCAL_MAP_H_
#define ROOMCAT_CORE_LASER_LOCAL_MAP_H_

// Local maps (SPEC §5, paper §3.2): a short tour of scans merged into one map
// in the frame of its first scan. Each scan is registered against the map
// built so far (seeded by odometry), its layer-3 parts are transformed into
// the map, and parts seen again (positions within 0.10 m, normals within 30°)
// are merged into one.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/common/status.h"
#include "core/laser/pose2.h"
#include "core/laser/registration.h"
#include "core/laser/scan_view.h"
#include "core/laser/vocabulary.h"
#include "core/lmvg/lmvg.h"

namespace roomcat::laser {

struct LocalMapOptions {
  int scans_per_map = 225;  // N, scans of one short tour (paper §7.1.5)
  RegistrationOptions registration;  // scan-to-map front end
  double merge_distance = 0.10;      // m; parts this close (and ...)
  double merge_normal_angle =
      0.523599;  // rad (30°); ... normals this close merge
  Status Validate() const;
};

struct LocalMap {
  // Layer-3 parts in the map frame; part_type is the layer-3 type.
  std::vector<lmvg::Node> parts;
  std::vector<int> observations;  // per part: scans that saw it
  std::vector<Pose2> poses;       // per scan: registered pose in the map frame
  std::vector<Eigen::Vector2d> points;  // registration map (for drawing)
  // Scans after the first whose registration fell back to the odometry seed
  // (too few matches, or a correction beyond the limits).
  int seed_fallbacks = 0;
};

class LocalMapBuilder {
 public:
  // `vocabulary` must outlive the builder.
  LocalMapBuilder(const Vocabulary* vocabulary, LocalMapOptions options = {});

  // Adds one scan taken at odometry pose `odometry` (any fixed odometry
  // frame). The first scan defines the map frame.
  Status AddScan(const ScanView& scan, const Pose2& odometry);
  // An already parsed scan (e.g. parsed in parallel beforehand).
  Status AddParsedScan(const ScanView& scan, const ParsedScan& parsed,
                       const Pose2& odometry);

  int scans() const { return static_cast<int>(map_.poses.size()); }
  // The map so far; the builder can go on afterwards.
  const LocalMap& map() const { return map_; }
  // Moves the map out and resets the builder for the next tour.
  LocalMap Finish();

 private:
  void MergePart(const lmvg::Node& part);

  const Vocabulary* vocabulary_;
  LocalMapOptions options_;
  ScanToMapRegistration registration_;
  LocalMap map_;
  Pose2 last_odometry_;
  // Hash grid over part positions (cell = merge_distance) for merging.
  std::unordered_map<std::int64_t, std::vector<int>> part_grid_;
};

}  // namespace roomcat::laser

#endif  // ROOMCAT_CORE_LASER_LOCAL_MAP_H_
