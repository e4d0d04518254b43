#include "tests/core/rosbag/bag_fixtures.h"

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/rosbag/messages.h"

namespace roomcat::rosbag::testing {

const sensor::Pose2D kLaserMount = {0.1, 0.02, std::numbers::pi / 2};

sensor::LaserScan NeatoScan(double t) {
  sensor::LaserScan s;
  s.stamp = t;
  s.frame_id = "base_laser_link";
  s.angle_min = 0.0f;
  s.angle_increment = static_cast<float>(std::numbers::pi / 180.0);
  s.angle_max = 360 * s.angle_increment;
  s.range_min = 0.06f;
  s.range_max = 5.0f;
  s.scan_time = 0.2f;
  for (int i = 0; i < 361; ++i) {
    s.ranges.push_back(i % 7 == 0 ? 0.0f : 1.0f + 0.01f * static_cast<float>(i % 50));
    s.intensities.push_back(static_cast<float>(i % 3));
  }
  return s;
}

std::string TinyPng() {
  cv::Mat m(6, 8, CV_8UC3, cv::Scalar(10, 200, 30));
  std::vector<uchar> png;
  cv::imencode(".png", m, png);
  return std::string(png.begin(), png.end());
}

sensor::Pose2D RecordingPose(const Recording& r, double t) {
  const double dt = t - r.start;
  return {0.1 * dt, 0.0, sensor::NormalizeAngle(0.05 * dt)};
}

Status WriteRecording(BagWriter& w, const Recording& r) {
  const Dialect d = w.dialect();
  RC_RETURN_IF_ERROR(w.AddTopic("/scan", TypeName(MessageKind::kLaserScan, d)));
  if (r.odometry) RC_RETURN_IF_ERROR(w.AddTopic("/odom", TypeName(MessageKind::kOdometry, d)));
  if (r.tf) RC_RETURN_IF_ERROR(w.AddTopic("/tf", TypeName(MessageKind::kTf, d)));
  if (r.image) {
    RC_RETURN_IF_ERROR(
        w.AddTopic("/camera/image_raw/compressed", TypeName(MessageKind::kCompressedImage, d)));
  }
  auto ns = [](double t) { return StampToNanos(t); };
  // Odometry from half a period before the first scan to half after the last.
  for (int i = -1; i <= 2 * r.scans; ++i) {
    const double t = r.start + i * r.scan_period / 2;
    if (r.odometry) {
      RC_RETURN_IF_ERROR(w.Write(
          "/odom", ns(t),
          EncodeOdometry({t, RecordingPose(r, t), std::nullopt}, d, "odom", "base_link")));
    }
    if (r.tf) {
      // The laser's mounting (turned 90°, as a TurtleBot 4's), then odometry.
      std::vector<Transform> tf = {{t, "base_link", "base_laser_link", kLaserMount},
                                   {t, "odom", "base_link", RecordingPose(r, t)}};
      RC_RETURN_IF_ERROR(w.Write("/tf", ns(t), EncodeTf(tf, d)));
    }
  }
  for (int i = 0; i < r.scans; ++i) {
    const double t = r.start + i * r.scan_period;
    RC_RETURN_IF_ERROR(
        w.Write("/scan", ns(t) + 1000, EncodeLaserScan(NeatoScan(t), d, "base_laser_link")));
  }
  if (r.image) {
    sensor::Image im;
    im.format = "png";
    im.data = TinyPng();
    const double t = r.start + 1.0;
    RC_RETURN_IF_ERROR(w.Write("/camera/image_raw/compressed", ns(t),
                               EncodeCompressedImage(im, t, d, "camera")));
  }
  return Status::Ok();
}

}  // namespace roomcat::rosbag::testing
