#ifndef ROOMCAT_CORE_SIM_LASER_MODEL_H_
#define ROOMCAT_CORE_SIM_LASER_MODEL_H_

// The simulated laser (SPEC §3): by default a Hokuyo URG-04LX on a Pioneer
// P3-DX; other named models (NamedLaserModel) for robots with other lasers.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/sensor/sensor_types.h"
#include "core/sim/ray_caster.h"

namespace roomcat::sim {

struct LaserModelOptions {
  std::string model = "urg-04lx";  // the name it was made from (metadata only)
  int beams = 682;  // URG-04LX: 682 of 1024 steps
  double angle_increment_rad = 0.0061359231515425;  // 360° / 1024 = 0.3516°
  double range_min_m = 0.02;
  double range_max_m = 5.6;
  double rate_hz = 10.0;
  double noise_sigma_near_m = 0.01;  // σ below noise_near_limit_m
  double noise_near_limit_m = 1.0;
  double noise_sigma_far_fraction =
      0.01;                           // σ = fraction × range beyond the limit
  double dropout_probability = 0.01;  // beam returns nothing (NaN)
  // A beam that hits a dark or glass segment (SimulateScan's `dark`)
  // returns nothing with this probability (clustered dropouts).
  double dark_loss_probability = 0.9;

  Status Validate() const;
};

// The named laser models (core/sim/DATASET.md "Sensors"):
//   urg-04lx     SPEC §3: 682 beams, 0.3516°, 240°, 0.02–5.6 m, σ 1 cm / 1 %
//   lidar-360    low-cost 360° lidar: 360 beams, 1°, 0.15–12 m, σ 2 cm / 2 %
//   scanner-270  270° scanner: 811 beams, 0.3333°, 0.05–25 m, σ 1 cm / 0.5 %
// All at 10 Hz (the tours' rate) with their random dropouts.
Result<LaserModelOptions> NamedLaserModel(const std::string& name);
std::vector<std::string> LaserModelNames();

// Simulates one scan from `pose` (the sensor frame = robot frame). Beams
// with no hit within range_max are +inf; dropouts NaN (both "no return",
// SPEC §2). Field of view is centred on the robot's heading. `dark`, when
// given, flags the caster's segments (by index) that are dark or glass.
sensor::LaserScan SimulateScan(const RayCaster& caster,
                               const sensor::Pose2D& pose, double stamp,
                               const LaserModelOptions& options,
                               std::mt19937_64* rng,
                               const std::vector<std::uint8_t>* dark = nullptr);

}  // namespace roomcat::sim

#endif  // ROOMCAT_CORE_SIM_LASER_MODEL_H_
