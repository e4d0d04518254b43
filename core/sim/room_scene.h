#ifndef ROOMCAT_CORE_SIM_ROOM_SCENE_H_
#define ROOMCAT_CORE_SIM_ROOM_SCENE_H_

// What the laser sees from one room (SPEC §3): the walls of the whole flat
// with open interior doors cut out of them, closed doors, and the fixtures
// (and furniture) as boxes; plus where the robot may drive.

#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <cstdint>
#include <vector>

#include "core/common/status.h"
#include "core/sim/floor_plan.h"
#include "core/sim/ray_caster.h"
#include "core/sim/room_extraction.h"
#include "core/sim/tour.h"

namespace roomcat::sim {

struct SceneOptions {
  // Interior doors are open with this probability (else closed); doors to the
  // outside of the flat are always closed (SPEC §3).
  double interior_door_open_probability = 0.7;
  // Box labels the laser sees (at 0.3 m height): r2v fixtures and closets,
  // and the procedural generator's furniture.
  std::vector<std::string> obstacle_labels = {
      "washing_basin", "bathtub", "toilet", "cooking_counter", "closet",
      "bed",           "sofa",    "table",  "cabinet",         "wardrobe"};
  // A door cuts a wall when both its ends lie within this distance of the
  // wall's line.
  double door_wall_tolerance_m = 0.12;
  RayCasterOptions ray_caster;

  Status Validate() const;
};

enum class SceneSegmentKind {
  kWall = 0,
  kClosedDoor = 1,
  kOpenDoor = 2,
  kFixture = 3
};

struct SceneSegment {
  Segment segment;
  SceneSegmentKind kind = SceneSegmentKind::kWall;
};

struct RoomScene {
  std::vector<SceneSegment>
      segments;      // everything, incl. open doors (not obstacles)
  RayCaster caster;  // the obstacles only
  // Per caster segment: 1 for a window (a closed door to the outside of the
  // flat, SPEC §3), glass for the clustered dropouts of the laser.
  std::vector<std::uint8_t> caster_windows;
  FreeSpace free_space;
  int doors_open = 0;
  int doors_closed = 0;
};

// Builds the scene of `room` (a region of `rooms`, extracted from `plan`),
// drawing the door states from `rng`.
Result<RoomScene> BuildRoomScene(const FloorPlan& plan, const PlanRooms& rooms,
                                 const RoomRegion& room,
                                 const SceneOptions& scene_options,
                                 const TourOptions& tour_options,
                                 std::mt19937_64* rng);

// The room's cells not covered by obstacle fixtures (255 = free).
cv::Mat1b RoomFreeMask(const FloorPlan& plan, const PlanRooms& rooms,
                       const RoomRegion& room,
                       const SceneOptions& scene_options);

// Walls minus the given door openings (used by BuildRoomScene; exposed for
// tests).
std::vector<Segment> CutDoorsFromWalls(const std::vector<Segment>& walls,
                                       const std::vector<Segment>& open_doors,
                                       double tolerance);

}  // namespace roomcat::sim

#endif  // ROOMCAT_CORE_SIM_ROOM_SCENE_H_
