#include "core/sim/room_simulator.h"

#include <cmath>
#include <random>

#include "core/common/options.h"

namespace roomcat::sim {

Status RoomSimulationOptions::Validate() const {
  RC_RETURN_IF_ERROR(laser.Validate());
  RC_RETURN_IF_ERROR(tour.Validate());
  RC_RETURN_IF_ERROR(odometry.Validate());
  RC_RETURN_IF_ERROR(scene.Validate());
  if (min_tours < 1 || max_tours < min_tours) {
    return InvalidArgumentError(
        "simulation: need 1 <= min_tours <= max_tours, got " +
        std::to_string(min_tours) + ", " + std::to_string(max_tours));
  }
  if (std::abs(laser.rate_hz - tour.rate_hz) > 1e-9) {
    return InvalidArgumentError(
        "simulation: laser.rate_hz and tour.rate_hz must agree");
  }
  RC_RETURN_IF_ERROR(CheckRange("simulation.dark_segment_fraction",
                                dark_segment_fraction, 0.0, 1.0));
  return CheckRange("simulation.tour_gap_s", tour_gap_s, 0.0, 1e6);
}

Result<SimulatedRoom> SimulateRoom(const FloorPlan& plan,
                                   const PlanRooms& rooms,
                                   const RoomRegion& room,
                                   const RoomSimulationOptions& o,
                                   uint64_t seed) {
  RC_RETURN_IF_ERROR(o.Validate());
  // Separate streams for scene, tours, odometry and laser: changing one
  // model does not reshuffle the others.
  std::mt19937_64 scene_rng(MixSeed(seed, 1));
  std::mt19937_64 tour_rng(MixSeed(seed, 2));
  std::mt19937_64 odom_rng(MixSeed(seed, 3));
  std::mt19937_64 laser_rng(MixSeed(seed, 4));
  SimulatedRoom out;
  RC_ASSIGN_OR_RETURN(out.scene, BuildRoomScene(plan, rooms, room, o.scene,
                                                o.tour, &scene_rng));
  // Dark and glass segments, from a stream of their own.
  std::vector<std::uint8_t> dark;
  if (o.dark_segment_fraction > 0) {
    std::mt19937_64 dark_rng(MixSeed(seed, 5));
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    dark = out.scene.caster_windows;
    dark.resize(out.scene.caster.segments().size(), 0);
    for (auto& d : dark) {
      const bool draw = u01(dark_rng) < o.dark_segment_fraction;
      d = (d != 0 || draw) ? 1 : 0;
    }
  }
  const int tours =
      std::uniform_int_distribution<int>(o.min_tours, o.max_tours)(tour_rng);
  const double dt = 1.0 / o.tour.rate_hz;
  double t0 = 0.0;
  for (int k = 0; k < tours; ++k) {
    SimulatedTour tour;
    RC_ASSIGN_OR_RETURN(tour.truth,
                        PlanTour(out.scene.free_space, o.tour, &tour_rng));
    tour.odometry = SimulateOdometry(tour.truth, {}, o.odometry, &odom_rng);
    for (size_t i = 0; i < tour.truth.size(); ++i) {
      if (i > 0) {
        const auto d = sensor::Between(tour.truth[i - 1], tour.truth[i]);
        tour.path_length_m += std::hypot(d.x, d.y);
        tour.rotation_rad += std::abs(d.yaw);
      }
      tour.scans.push_back(SimulateScan(out.scene.caster, tour.truth[i],
                                        t0 + static_cast<double>(i) * dt,
                                        o.laser, &laser_rng,
                                        dark.empty() ? nullptr : &dark));
    }
    t0 += static_cast<double>(tour.truth.size()) * dt + o.tour_gap_s;
    out.tours.push_back(std::move(tour));
  }
  return out;
}

}  // namespace roomcat::sim
