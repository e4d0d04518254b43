#ifndef ROOMCAT_CORE_SIM_ROOM_SIMULATOR_H_
#define ROOMCAT_CORE_SIM_ROOM_SIMULATOR_H_

// One simulated room visit (SPEC §3): door states, 1-3 short tours of N scans
// each with odometry drift; ground truth kept apart.

#include <cstdint>
#include <vector>

#include "core/common/status.h"
#include "core/sensor/sensor_types.h"
#include "core/sim/laser_model.h"
#include "core/sim/room_extraction.h"
#include "core/sim/room_scene.h"
#include "core/sim/tour.h"

namespace roomcat::sim {

struct RoomSimulationOptions {
  LaserModelOptions laser;
  TourOptions tour;
  OdometryNoiseOptions odometry;
  SceneOptions scene;
  int min_tours =
      1;  // tours per room drawn uniformly in [min_tours, max_tours]
  int max_tours = 3;
  double tour_gap_s = 10.0;  // time between the end of a tour and the next one
  // Clustered dropouts (core/sim/DATASET.md "Sensors"): this share of the
  // wall and furniture segments, drawn per room visit, is dark or glass, and
  // so are the windows (closed doors to the outside) whenever it is > 0; the
  // laser loses laser.dark_loss_probability of the beams that hit them.
  // 0: none (and no random draws: the data of the default is unchanged).
  double dark_segment_fraction = 0.0;

  Status Validate() const;
};

struct SimulatedTour {
  std::vector<sensor::Pose2D> truth;  // ground truth, evaluation only
  std::vector<sensor::Pose2D>
      odometry;  // what the robot believes; starts at (0, 0, 0)
  std::vector<sensor::LaserScan> scans;
  double path_length_m = 0.0;
  double rotation_rad = 0.0;
};

struct SimulatedRoom {
  RoomScene scene;
  std::vector<SimulatedTour> tours;
};

Result<SimulatedRoom> SimulateRoom(const FloorPlan& plan,
                                   const PlanRooms& rooms,
                                   const RoomRegion& room,
                                   const RoomSimulationOptions& options,
                                   uint64_t seed);

}  // namespace roomcat::sim

#endif  // ROOMCAT_CORE_SIM_ROOM_SIMULATOR_H_
