#include "core/sim/laser_model.h"

#include <cmath>
#include <limits>

#include "core/common/options.h"

namespace roomcat::sim {

Status LaserModelOptions::Validate() const {
  if (beams < 2) return InvalidArgumentError("laser.beams must be >= 2");
  return FirstError(
      {CheckPositive("laser.angle_increment_rad", angle_increment_rad),
       CheckRange("laser.range_min_m", range_min_m, 0.0, range_max_m),
       CheckPositive("laser.range_max_m", range_max_m),
       CheckPositive("laser.rate_hz", rate_hz),
       CheckRange("laser.noise_sigma_near_m", noise_sigma_near_m, 0.0, 1.0),
       CheckRange("laser.noise_near_limit_m", noise_near_limit_m, 0.0, 1e3),
       CheckRange("laser.noise_sigma_far_fraction", noise_sigma_far_fraction,
                  0.0, 1.0),
       CheckRange("laser.dropout_probability", dropout_probability, 0.0, 1.0),
       CheckRange("laser.dark_loss_probability", dark_loss_probability, 0.0,
                  1.0),
       beams * angle_increment_rad <= 2 * 3.14159265358979 + 1e-9
           ? Status::Ok()
           : InvalidArgumentError(
                 "laser.beams * angle_increment exceeds 360°")});
}

std::vector<std::string> LaserModelNames() {
  return {"urg-04lx", "lidar-360", "scanner-270"};
}

Result<LaserModelOptions> NamedLaserModel(const std::string& name) {
  LaserModelOptions o;  // urg-04lx
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  if (name == "urg-04lx") return o;
  if (name == "lidar-360") {
    o.model = name;
    o.beams = 360;
    o.angle_increment_rad = 1.0 * kDeg;
    o.range_min_m = 0.15;
    o.range_max_m = 12.0;
    o.noise_sigma_near_m = 0.02;
    o.noise_sigma_far_fraction = 0.02;
    return o;
  }
  if (name == "scanner-270") {
    o.model = name;
    o.beams = 811;
    o.angle_increment_rad = 270.0 / 810.0 * kDeg;
    o.range_min_m = 0.05;
    o.range_max_m = 25.0;
    o.noise_sigma_near_m = 0.01;
    o.noise_sigma_far_fraction = 0.005;
    o.dropout_probability = 0.005;
    return o;
  }
  std::string known;
  for (const auto& n : LaserModelNames()) known += (known.empty() ? "" : ", ") + n;
  return InvalidArgumentError("unknown laser model \"" + name + "\" (known: " +
                              known + ")");
}

sensor::LaserScan SimulateScan(const RayCaster& caster,
                               const sensor::Pose2D& pose, double stamp,
                               const LaserModelOptions& o,
                               std::mt19937_64* rng,
                               const std::vector<std::uint8_t>* dark) {
  sensor::LaserScan s;
  s.stamp = stamp;
  s.frame_id = "laser";
  s.angle_increment = static_cast<float>(o.angle_increment_rad);
  const double half = 0.5 * (o.beams - 1) * o.angle_increment_rad;
  s.angle_min = static_cast<float>(-half);
  s.angle_max = static_cast<float>(half);
  s.scan_time = static_cast<float>(1.0 / o.rate_hz);
  s.time_increment = 0.0f;  // the simulator takes each scan at one instant
  s.range_min = static_cast<float>(o.range_min_m);
  s.range_max = static_cast<float>(o.range_max_m);
  s.ranges.resize(static_cast<size_t>(o.beams));
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vec2 origin{pose.x, pose.y};
  for (int i = 0; i < o.beams; ++i) {
    const double a = pose.yaw - half + i * o.angle_increment_rad;
    // Draw both random numbers for every beam so that one beam's outcome does
    // not shift the random stream of the others.
    const double z = unit(*rng);
    const double drop = u01(*rng);
    int hit = -1;
    double r = caster.Cast(origin, a, o.range_max_m, &hit);
    // A dark or glass surface loses most beams; the same draw as the random
    // dropouts, so the stream does not depend on what the beam hit.
    const bool dark_hit = dark != nullptr && hit >= 0 &&
                          static_cast<size_t>(hit) < dark->size() &&
                          (*dark)[static_cast<size_t>(hit)] != 0;
    float out;
    if (drop < o.dropout_probability ||
        (dark_hit && drop < o.dark_loss_probability)) {
      out = std::numeric_limits<float>::quiet_NaN();
    } else if (r < 0) {
      out = std::numeric_limits<float>::infinity();
    } else {
      const double sigma = r < o.noise_near_limit_m
                               ? o.noise_sigma_near_m
                               : o.noise_sigma_far_fraction * r;
      r += sigma * z;
      out = (r < o.range_min_m || r > o.range_max_m)
                ? std::numeric_limits<float>::infinity()
                : static_cast<float>(r);
    }
    s.ranges[static_cast<size_t>(i)] = out;
  }
  return s;
}

}  // namespace roomcat::sim
