#ifndef ROOMCAT_TESTS_CORE_ROSBAG_BAG_FIXTURES_H_
#define ROOMCAT_TESTS_CORE_ROSBAG_BAG_FIXTURES_H_

// Small recordings the bag tests write themselves (no ../shared needed).

#include <string>
#include <vector>

#include "core/rosbag/bag.h"
#include "core/sensor/sensor_types.h"

namespace roomcat::rosbag::testing {

// A Neato-like scan: 361 beams over 360°, range_min 0.06, every 7th beam 0
// (the driver's "no return"), stamp t.
sensor::LaserScan NeatoScan(double t);
// A PNG of 8 x 6 pixels.
std::string TinyPng();

// base_link -> base_laser_link in the recordings with tf.
extern const sensor::Pose2D kLaserMount;

struct Recording {
  int scans = 30;
  double scan_period = 0.2;  // s
  double start = 1000.0;     // header stamp of the first scan
  bool odometry = true;      // nav_msgs/Odometry on /odom at twice the scan rate
  bool tf = false;  // odom -> base_link and base_link -> base_laser_link on /tf instead
  bool image = true;         // CompressedImage on /camera/image_raw/compressed
};

// Writes a recording: the robot drives along x at 0.1 m/s turning at 0.05 rad/s.
Status WriteRecording(BagWriter& w, const Recording& r);
// The pose the recording's robot has at time t.
sensor::Pose2D RecordingPose(const Recording& r, double t);

}  // namespace roomcat::rosbag::testing

#endif  // ROOMCAT_TESTS_CORE_ROSBAG_BAG_FIXTURES_H_
