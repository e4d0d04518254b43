#include "core/sim/room_scene.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <set>

#include "core/common/options.h"

namespace roomcat::sim {
namespace {

// Pieces of a wall shorter than this after cutting are dropped (slivers).
constexpr double kMinPiece = 1e-3;

}  // namespace

Status SceneOptions::Validate() const {
  RC_RETURN_IF_ERROR(ray_caster.Validate());
  return FirstError(
      {CheckRange("scene.interior_door_open_probability",
                  interior_door_open_probability, 0.0, 1.0),
       CheckPositive("scene.door_wall_tolerance_m", door_wall_tolerance_m)});
}

std::vector<Segment> CutDoorsFromWalls(const std::vector<Segment>& walls,
                                       const std::vector<Segment>& open_doors,
                                       double tol) {
  std::vector<Segment> out;
  for (const Segment& w : walls) {
    const double len = w.Length();
    if (len < kMinPiece) continue;
    const Vec2 u = (w.b - w.a) * (1.0 / len);
    std::vector<std::pair<double, double>> cuts;
    for (const Segment& d : open_doors) {
      if (std::abs(u.Cross(d.a - w.a)) > tol ||
          std::abs(u.Cross(d.b - w.a)) > tol)
        continue;
      double t0 = u.Dot(d.a - w.a), t1 = u.Dot(d.b - w.a);
      if (t0 > t1) std::swap(t0, t1);
      t0 = std::max(t0, 0.0);
      t1 = std::min(t1, len);
      if (t1 > t0) cuts.push_back({t0, t1});
    }
    std::sort(cuts.begin(), cuts.end());
    double t = 0.0;
    for (const auto& [c0, c1] : cuts) {
      if (c0 - t > kMinPiece) out.push_back({w.a + u * t, w.a + u * c0});
      t = std::max(t, c1);
    }
    if (len - t > kMinPiece) out.push_back({w.a + u * t, w.b});
  }
  return out;
}

cv::Mat1b RoomFreeMask(const FloorPlan& plan, const PlanRooms& rooms,
                       const RoomRegion& room, const SceneOptions& so) {
  const std::set<std::string> labels(so.obstacle_labels.begin(),
                                     so.obstacle_labels.end());
  cv::Mat1b room_free = rooms.Mask(room.region);
  for (const auto& f : plan.fixtures) {
    if (!labels.count(f.label)) continue;
    const cv::Point p0 = rooms.grid.ToCell(f.box.x0, f.box.y0);
    const cv::Point p1 = rooms.grid.ToCell(f.box.x1, f.box.y1);
    cv::rectangle(room_free, p0, p1, cv::Scalar(0), cv::FILLED);
  }
  return room_free;
}

Result<RoomScene> BuildRoomScene(const FloorPlan& plan, const PlanRooms& rooms,
                                 const RoomRegion& room, const SceneOptions& so,
                                 const TourOptions& tour_options,
                                 std::mt19937_64* rng) {
  RC_RETURN_IF_ERROR(so.Validate());
  if (rooms.doors.size() != plan.doors.size()) {
    return InvalidArgumentError("door classification does not match the plan");
  }
  RoomScene scene;
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Segment> open_doors, closed_doors;
  std::vector<std::uint8_t> closed_exterior;
  for (size_t i = 0; i < plan.doors.size(); ++i) {
    // Draw for every door so the stream does not depend on the classification.
    const bool open_draw = u01(*rng) < so.interior_door_open_probability;
    const bool open = open_draw && !rooms.doors[i].exterior;
    (open ? open_doors : closed_doors).push_back(plan.doors[i]);
    if (!open) closed_exterior.push_back(rooms.doors[i].exterior ? 1 : 0);
  }
  scene.doors_open = static_cast<int>(open_doors.size());
  scene.doors_closed = static_cast<int>(closed_doors.size());
  std::vector<Segment> obstacles =
      CutDoorsFromWalls(plan.walls, open_doors, so.door_wall_tolerance_m);
  for (const auto& s : obstacles)
    scene.segments.push_back({s, SceneSegmentKind::kWall});
  scene.caster_windows.assign(obstacles.size(), 0);
  for (size_t i = 0; i < closed_doors.size(); ++i) {
    scene.segments.push_back({closed_doors[i], SceneSegmentKind::kClosedDoor});
    obstacles.push_back(closed_doors[i]);
    scene.caster_windows.push_back(closed_exterior[i]);
  }
  for (const auto& s : open_doors)
    scene.segments.push_back({s, SceneSegmentKind::kOpenDoor});
  const std::set<std::string> labels(so.obstacle_labels.begin(),
                                     so.obstacle_labels.end());
  for (const auto& f : plan.fixtures) {
    if (!labels.count(f.label)) continue;
    const Box& b = f.box;
    const Vec2 c[4] = {{b.x0, b.y0}, {b.x1, b.y0}, {b.x1, b.y1}, {b.x0, b.y1}};
    for (int k = 0; k < 4; ++k) {
      const Segment s{c[k], c[(k + 1) % 4]};
      scene.segments.push_back({s, SceneSegmentKind::kFixture});
      obstacles.push_back(s);
      scene.caster_windows.push_back(0);
    }
  }
  const cv::Mat1b room_free = RoomFreeMask(plan, rooms, room, so);
  const GridGeometry& g = rooms.grid;
  RC_ASSIGN_OR_RETURN(scene.caster,
                      RayCaster::Create(std::move(obstacles), so.ray_caster));
  RC_ASSIGN_OR_RETURN(scene.free_space,
                      ComputeFreeSpace(g, room_free, tour_options));
  return scene;
}

}  // namespace roomcat::sim
