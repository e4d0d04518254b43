// Real-data check of the local-map front end (SPEC §5): on every CARMEN log
// in ../shared/data/carmen, the relative pose error over windows of N = 225
// scans of (a) raw odometry and (b) our odometry-seeded scan-to-map
// registration, both against the logs' corrected (SLAM) poses.
//
// For each non-overlapping window [k, k + N), the window's end pose relative
// to its start is compared with the corrected relative pose:
//   e = Δ_gt⁻¹ ∘ Δ_est, translation error |e.xy| and rotation error |e.yaw|.
// FLASER x y theta is the corrected laser pose. These "corrected" logs carry
// NO raw odometry: FLASER's odom fields repeat the corrected pose, and each
// scan's following ODOM line equals it too (checked: --odometry odom-after
// gives exactly 0 error; the ODOM line before a scan is the previous scan's
// corrected pose). Timestamps are printed with 6 significant digits (all
// equal within a log), so nothing can be realigned by time.
//
// So the default odometry is synthetic: the corrected increments corrupted
// with SPEC §3's drift model (σ 2 % of distance per axis, 1°/m heading,
// 2 % of rotation), seeded per log (seed printed). --odometry odom-before
// uses the ODOM line before each scan (a one-scan lag of the corrected pose).
//
// usage: laser_carmen_registration_eval [CARMEN_DIR] [--window N] [--svg DIR]
// CARMEN_DIR defaults to $ROOMCAT_SHARED_DATA/carmen, or ../shared/data/carmen
// beside the project root.
// Prints a Markdown table (the one in
// docs/experiments/2026-12-13-laser-registration.md).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/laser/pose2.h"
#include "core/laser/registration.h"
#include "core/laser/scan_view.h"
#include "core/sensor/carmen.h"

namespace {

using roomcat::laser::Pose2;

struct Frame {
  roomcat::sensor::LaserScan scan;
  Pose2 corrected;
  Pose2 odometry;
};

Pose2 ToPose(const roomcat::sensor::Pose2D& p) { return {p.x, p.y, p.yaw}; }

struct Errors {
  double trans = 0.0;  // m
  double rot = 0.0;    // rad
};

Errors Error(const Pose2& est, const Pose2& gt) {
  const Pose2 e = roomcat::laser::Between(gt, est);
  return {std::hypot(e.x, e.y), std::abs(e.yaw)};
}

// Real logs: 1° beams reach 50 m, so normals need a wider neighbourhood and
// the map a coarser resolution than the 0.35° Hokuyo in rooms.
roomcat::laser::RegistrationOptions CarmenOptions() {
  roomcat::laser::RegistrationOptions o;
  o.normal_min_points = 3;
  o.map_resolution = 0.10;
  o.source_stride = 1;
  o.max_correspondence = 0.3;
  o.min_correspondence = 0.1;
  o.normal_radius = 0.5;
  o.search_cell = 0.5;
  o.point_sigma = 0.05;
  // These logs keep a scan every ~0.5–1 m, and the ODOM line before a scan is
  // not taken at the scan's instant: seeds are off by up to ~0.2 m / 0.3 rad
  // per scan, beyond ICP's capture range, hence the coarse search and a
  // looser prior.
  o.yaw_search_half_range = 0.35;
  o.yaw_search_step = 0.01;
  o.xy_search_half_range = 0.24;
  o.xy_search_step = 0.04;
  o.search_inlier_distance = 0.10;
  o.prior_xy_per_m = 0.15;
  o.prior_yaw_per_m = 0.15;
  o.prior_yaw_per_rad = 0.3;
  o.max_correction_xy = 0.6;
  o.max_correction_yaw = 0.5;
  return o;
}

// $ROOMCAT_SHARED_DATA, or ../shared/data beside the project root.
std::filesystem::path SharedData() {
  const char* env = std::getenv("ROOMCAT_SHARED_DATA");
  if (env != nullptr && *env != '\0') return env;
  return std::filesystem::path(ROOMCAT_SOURCE_DIR) / ".." / "shared" / "data";
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dir;
  int window = 225;
  std::string odometry_mode =
      "synthetic";  // synthetic | odom-before | odom-after
  std::uint32_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--odometry" && i + 1 < argc) {
      odometry_mode = argv[++i];
    } else if (a == "--seed" && i + 1 < argc) {
      seed = static_cast<std::uint32_t>(std::atoi(argv[++i]));
    } else if (a == "--window" && i + 1 < argc) {
      window = std::max(2, std::atoi(argv[++i]));
    } else if (dir.empty()) {
      dir = a;
    } else {
      std::fprintf(stderr,
                   "usage: %s [CARMEN_DIR] [--window N] [--odometry "
                   "synthetic|odom-before|"
                   "odom-after] [--seed S]\n",
                   argv[0]);
      return 2;
    }
  }
  if (dir.empty()) dir = SharedData() / "carmen";
  if (!std::filesystem::exists(dir)) {
    std::fprintf(stderr, "no CARMEN directory (%s absent): nothing to do\n",
                 dir.c_str());
    return 0;
  }
  if (odometry_mode != "synthetic" && odometry_mode != "odom-before" &&
      odometry_mode != "odom-after") {
    std::fprintf(stderr,
                 "--odometry must be synthetic, odom-before or odom-after\n");
    return 2;
  }
  const bool odometry_after = odometry_mode == "odom-after";
  std::printf("odometry: %s%s, window %d scans\n\n", odometry_mode.c_str(),
              odometry_mode == "synthetic"
                  ? (", seed " + std::to_string(seed)).c_str()
                  : "",
              window);
  std::vector<std::filesystem::path> logs;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 7 && name.find(".log") != std::string::npos)
      logs.push_back(e.path());
  }
  std::sort(logs.begin(), logs.end());
  std::printf(
      "| log | scans | windows | odometry trans (m) | registration trans (m) | "
      "odometry rot (°) | registration rot (°) | reg. better (windows) | "
      "ms/scan |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  int logs_better = 0, logs_total = 0;
  for (const auto& path : logs) {
    auto reader = roomcat::sensor::CarmenReader::Open(path);
    if (!reader.ok()) {
      std::fprintf(stderr, "%s\n", reader.status().ToString().c_str());
      return 1;
    }
    std::vector<Frame> frames;
    bool have_odometry = false;
    std::size_t pending = 0;  // first frame still waiting for its ODOM line
    Pose2 last_odometry;
    roomcat::sensor::CarmenRecord rec;
    while (true) {
      auto more = (*reader)->Next(&rec);
      if (!more.ok()) {
        std::fprintf(stderr, "%s\n", more.status().ToString().c_str());
        return 1;
      }
      if (!*more) break;
      if (rec.kind == roomcat::sensor::CarmenRecord::Kind::kOdometry) {
        last_odometry = ToPose(rec.odometry.odometry.pose);
        have_odometry = true;
        for (; odometry_after && pending < frames.size(); ++pending) {
          frames[pending].odometry = last_odometry;
        }
        continue;
      }
      if (!have_odometry) continue;  // no raw odometry yet for this scan
      frames.push_back({std::move(rec.laser.scan), ToPose(rec.laser.laser_pose),
                        last_odometry});
    }
    if (odometry_after)
      frames.resize(pending);  // scans after the last ODOM line
    const std::string name = path.filename().string();
    const int n = static_cast<int>(frames.size());
    if (odometry_mode == "synthetic") {
      std::mt19937 rng(seed + static_cast<std::uint32_t>(
                                  std::hash<std::string>{}(name)&0xffff));
      std::normal_distribution<double> g(0.0, 1.0);
      const double kDegree = 3.14159265358979 / 180.0;
      Pose2 odom = n > 0 ? frames[0].corrected : Pose2{};
      for (int i = 0; i < n; ++i) {
        if (i > 0) {
          const Pose2 d = roomcat::laser::Between(frames[i - 1].corrected,
                                                  frames[i].corrected);
          const double dist = std::hypot(d.x, d.y);
          odom = odom * Pose2{d.x + 0.02 * dist * g(rng),
                              d.y + 0.02 * dist * g(rng),
                              d.yaw + 0.02 * std::abs(d.yaw) * g(rng) +
                                  kDegree * dist * g(rng)};
        }
        frames[i].odometry = odom;
      }
    }
    double odom_t = 0, reg_t = 0, odom_r = 0, reg_r = 0;
    int windows = 0, better = 0;
    double seconds = 0;
    for (int k = 0; k + window <= n; k += window) {
      roomcat::laser::ScanToMapRegistration reg(CarmenOptions());
      Pose2 pose;
      const auto t0 = std::chrono::steady_clock::now();
      for (int i = k; i < k + window; ++i) {
        const Pose2 step = roomcat::laser::Between(
            frames[std::max(k, i - 1)].odometry, frames[i].odometry);
        const Pose2 seed = i == k ? Pose2{} : pose * step;
        auto r =
            reg.AddScan(roomcat::laser::ViewOf(frames[i].scan), seed,
                        i == k ? std::nullopt : std::optional<Pose2>(step));
        if (!r.ok()) {
          std::fprintf(stderr, "%s scan %d: %s\n", name.c_str(), i,
                       r.status().ToString().c_str());
          return 1;
        }
        pose = r->pose;
      }
      seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
              .count();
      const Pose2 gt = roomcat::laser::Between(
          frames[k].corrected, frames[k + window - 1].corrected);
      const Pose2 od = roomcat::laser::Between(frames[k].odometry,
                                               frames[k + window - 1].odometry);
      const Errors eo = Error(od, gt), er = Error(pose, gt);
      odom_t += eo.trans;
      reg_t += er.trans;
      odom_r += eo.rot;
      reg_r += er.rot;
      better += er.trans < eo.trans;
      ++windows;
    }
    if (windows == 0) {
      std::printf("| %s | %d | 0 | – | – | – | – | – | – |\n", name.c_str(), n);
      continue;
    }
    ++logs_total;
    logs_better += reg_t < odom_t;
    const double deg = 180.0 / 3.14159265358979;
    std::printf("| %s | %d | %d | %.3f | %.3f | %.2f | %.2f | %d/%d | %.2f |\n",
                name.c_str(), n, windows, odom_t / windows, reg_t / windows,
                odom_r / windows * deg, reg_r / windows * deg, better, windows,
                1000.0 * seconds / (windows * window));
    std::fflush(stdout);
  }
  std::printf(
      "\nregistration has the lower mean translation error on %d of %d logs\n",
      logs_better, logs_total);
  return 0;
}
