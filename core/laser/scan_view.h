#ifndef ROOMCAT_CORE_LASER_SCAN_VIEW_H_
#define ROOMCAT_CORE_LASER_SCAN_VIEW_H_

// A non-owning view of a planar range scan: just what the laser pipeline
// needs from a ROS-style LaserScan (SPEC §2). Keeping the pipeline on this
// view lets it run on the sensor layer's LaserScan, on CARMEN scans and on
// simulated scans without copying ranges.

#include <Eigen/Core>
#include <cmath>
#include <span>
#include <vector>

#include "core/common/status.h"
#include "core/sensor/sensor_types.h"

namespace roomcat::laser {

struct ScanView {
  double angle_min = 0.0;        // rad, angle of beam 0 in the sensor frame
  double angle_increment = 0.0;  // rad between beams (may be negative)
  double range_min = 0.0;        // m; closer readings are no-returns
  double range_max = 0.0;        // m; farther readings are no-returns
  std::span<const float> ranges;

  int size() const { return static_cast<int>(ranges.size()); }

  // SPEC §2: outside [range_min, range_max], NaN or inf is "no return";
  // so are 0 and negative ranges (drivers write 0 or -1 for a lost beam),
  // even when range_min is 0 (docs/spec.md §4.1).
  bool IsReturn(int i) const {
    const float r = ranges[static_cast<std::size_t>(i)];
    return std::isfinite(r) && r > 0.0f && r >= range_min && r <= range_max;
  }
  double Angle(int i) const { return angle_min + angle_increment * i; }
  // Beam i's end point in the sensor frame (only meaningful for a return).
  Eigen::Vector2d Point(int i) const {
    const double r = ranges[static_cast<std::size_t>(i)];
    const double a = Angle(i);
    return {r * std::cos(a), r * std::sin(a)};
  }

  // Finite angles, a non-zero increment, 0 <= range_min < range_max.
  Status Validate() const;
};

// A view of a sensor-layer scan (no copy; `scan` must outlive the view).
inline ScanView ViewOf(const sensor::LaserScan& scan) {
  return {scan.angle_min, scan.angle_increment, scan.range_min, scan.range_max,
          scan.ranges};
}

// The beam end points of all returns, in the sensor frame.
std::vector<Eigen::Vector2d> ScanPoints(const ScanView& scan);

}  // namespace roomcat::laser

#endif  // ROOMCAT_CORE_LASER_SCAN_VIEW_H_
