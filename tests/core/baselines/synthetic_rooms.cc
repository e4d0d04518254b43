#include "tests/core/baselines/synthetic_rooms.h"

#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "core/common/categories.h"
#include "core/sim/laser_model.h"
#include "core/sim/ray_caster.h"

namespace roomcat::baselines::testing {
namespace {

void AddBox(std::vector<sim::Segment>* s, double x0, double y0, double x1,
            double y1) {
  s->push_back({{x0, y0}, {x1, y0}});
  s->push_back({{x1, y0}, {x1, y1}});
  s->push_back({{x1, y1}, {x0, y1}});
  s->push_back({{x0, y1}, {x0, y0}});
}

}  // namespace

sensor::RoomSession SimulatedRoom(RoomShape shape, std::uint64_t seed,
                                  int scans) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double w = 0, h = 0;
  std::vector<sim::Segment> segments;
  sim::Box furniture{0, 0, 0, 0};
  if (shape == RoomShape::kCorridor) {
    w = 6.0 + 3.0 * u(rng);
    h = 1.1 + 0.5 * u(rng);
  } else {
    w = 5.0 + 2.0 * u(rng);
    h = w * (0.85 + 0.15 * u(rng));
    const double bx = 1.0 + (w - 3.0) * u(rng), by = 1.0 + (h - 3.0) * u(rng);
    furniture = {bx, by, bx + 1.0, by + 0.8};
    AddBox(&segments, furniture.x0, furniture.y0, furniture.x1, furniture.y1);
  }
  AddBox(&segments, 0, 0, w, h);
  auto caster = sim::RayCaster::Create(segments);
  sensor::RoomSession session;
  session.robot_id = "test";
  session.session_id = (shape == RoomShape::kCorridor ? "corridor-" : "hall-") +
                       std::to_string(seed);
  const sim::LaserModelOptions laser;  // SPEC §3: noise and 1 % dropouts
  const double margin = 0.35;
  for (int i = 0; i < scans; ++i) {
    sensor::Pose2D pose;
    do {
      pose.x = margin + (w - 2 * margin) * u(rng);
      pose.y = margin + (h - 2 * margin) * u(rng);
    } while (pose.x > furniture.x0 - margin && pose.x < furniture.x1 + margin &&
             pose.y > furniture.y0 - margin && pose.y < furniture.y1 + margin);
    pose.yaw = 2 * std::numbers::pi * u(rng);
    session.scans.push_back(
        sim::SimulateScan(*caster, pose, 0.1 * i, laser, &rng));
  }
  return session;
}

sensor::RoomSession NoReturnRoom(int scans) {
  sensor::RoomSession session;
  session.session_id = "no-return";
  sensor::LaserScan scan;
  scan.angle_min = -2.0943951f;
  scan.angle_increment = 0.0061359f;
  scan.angle_max = scan.angle_min + 681 * scan.angle_increment;
  scan.range_min = 0.02f;
  scan.range_max = 5.6f;
  scan.ranges.assign(682, std::numeric_limits<float>::infinity());
  for (int i = 0; i < scans; ++i) {
    scan.stamp = 0.1 * i;
    session.scans.push_back(scan);
  }
  return session;
}

std::vector<categorize::TrainingRoom> CorridorsAndHalls(
    int per_shape, std::uint64_t seed, int scans,
    std::vector<sensor::RoomSession>* sessions) {
  const CategorySet& cats = CategorySet::Default();
  const CategoryId corridor = *cats.Find("CO"), hall = *cats.Find("LR");
  sessions->clear();
  sessions->reserve(2 * per_shape);
  std::vector<CategoryId> labels;
  for (int i = 0; i < per_shape; ++i) {
    sessions->push_back(
        SimulatedRoom(RoomShape::kCorridor, seed * 1000 + 2 * i, scans));
    labels.push_back(corridor);
    sessions->push_back(
        SimulatedRoom(RoomShape::kHall, seed * 1000 + 2 * i + 1, scans));
    labels.push_back(hall);
  }
  std::vector<categorize::TrainingRoom> rooms;
  for (std::size_t i = 0; i < sessions->size(); ++i)
    rooms.push_back({&(*sessions)[i], labels[i]});
  return rooms;
}

}  // namespace roomcat::baselines::testing
