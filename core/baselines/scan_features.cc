#include "core/baselines/scan_features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "core/common/options.h"

namespace roomcat::baselines {
namespace {

struct MeanStd {
  double mean = 0.0;
  double std = 0.0;
};

MeanStd Moments(const std::vector<double>& v) {
  MeanStd m;
  if (v.empty()) return m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  double var = 0.0;
  for (double x : v) var += (x - m.mean) * (x - m.mean);
  m.std = std::sqrt(var / static_cast<double>(v.size()));
  return m;
}

// Excess kurtosis m4 / σ⁴ − 3; 0 for a constant signal.
double Kurtosis(const std::vector<double>& v, const MeanStd& m) {
  if (v.empty() || m.std <= 1e-12) return 0.0;
  double m4 = 0.0;
  for (double x : v) m4 += std::pow(x - m.mean, 4);
  m4 /= static_cast<double>(v.size());
  return m4 / std::pow(m.std, 4) - 3.0;
}

// Caps a ratio that may blow up on degenerate shapes: features stay finite.
constexpr double kMaxRatio = 1e6;

}  // namespace

Status ScanFeatureOptions::Validate() const {
  if (dropout_run_max < 0) {
    return InvalidArgumentError(
        "scan_features.dropout_run_max must be >= 0, got " +
        std::to_string(dropout_run_max));
  }
  RC_RETURN_IF_ERROR(CheckRange("scan_features.min_return_fraction",
                                min_return_fraction, 0, 1));
  RC_RETURN_IF_ERROR(CheckPositive("scan_features.diff_clip", diff_clip));
  for (double t : gap_thresholds) {
    RC_RETURN_IF_ERROR(CheckPositive("scan_features.gap_thresholds[]", t));
  }
  return CheckRange("scan_features.relative_gap_ratio", relative_gap_ratio, 0,
                    1);
}

std::vector<std::string> ScanFeatureNames(const ScanFeatureOptions& options) {
  std::vector<std::string> names = {
      "diff_mean",        "diff_std",        "clipped_diff_mean",
      "clipped_diff_std", "range_mean",      "range_std",
      "range_kurtosis",   "norm_range_mean", "norm_range_std"};
  for (double t : options.gap_thresholds)
    names.push_back("gaps>" + FormatOptionValue(t));
  names.insert(
      names.end(),
      {"relative_gaps", "minima_distance", "minima_angle", "no_return_fraction",
       "area", "perimeter", "area_per_perimeter", "compactness", "eccentricity",
       "axis_ratio", "centroid_dist_mean", "centroid_dist_std"});
  for (int i = 1; i <= 7; ++i) names.push_back("hu" + std::to_string(i));
  return names;
}

std::vector<double> EffectiveRanges(const laser::ScanView& scan,
                                    const ScanFeatureOptions& options) {
  const int n = scan.size();
  int returns = 0;
  for (int i = 0; i < n; ++i) returns += scan.IsReturn(i) ? 1 : 0;
  if (n == 0 || returns < 3 || returns < options.min_return_fraction * n)
    return {};
  std::vector<double> r(n);
  int i = 0;
  while (i < n) {
    if (scan.IsReturn(i)) {
      r[i] = scan.ranges[i];
      ++i;
      continue;
    }
    int end = i;  // [i, end) is a run of no-returns
    while (end < n && !scan.IsReturn(end)) ++end;
    const bool inside = i > 0 && end < n;
    if (inside && end - i <= options.dropout_run_max) {
      const double a = scan.ranges[i - 1], b = scan.ranges[end];
      for (int k = i; k < end; ++k) {
        const double t = static_cast<double>(k - i + 1) / (end - i + 1);
        r[k] = a + t * (b - a);
      }
    } else {
      for (int k = i; k < end; ++k) r[k] = scan.range_max;
    }
    i = end;
  }
  return r;
}

Result<std::vector<float>> ExtractScanFeatures(
    const laser::ScanView& scan, const ScanFeatureOptions& options) {
  RC_RETURN_IF_ERROR(scan.Validate());
  const std::vector<double> r = EffectiveRanges(scan, options);
  if (r.empty()) return std::vector<float>{};
  const int n = static_cast<int>(r.size());
  std::vector<double> f;
  f.reserve(ScanFeatureNames(options).size());

  // B: beams.
  std::vector<double> diff(n - 1), clipped(n - 1);
  for (int i = 0; i + 1 < n; ++i) {
    diff[i] = std::abs(r[i + 1] - r[i]);
    clipped[i] = std::min(diff[i], options.diff_clip);
  }
  const MeanStd d = Moments(diff), dc = Moments(clipped), rr = Moments(r);
  const double rmax = *std::max_element(r.begin(), r.end());
  std::vector<double> norm(r);
  for (double& x : norm) x /= std::max(rmax, 1e-9);
  const MeanStd nr = Moments(norm);
  f.insert(f.end(), {d.mean, d.std, dc.mean, dc.std, rr.mean, rr.std,
                     Kurtosis(r, rr), nr.mean, nr.std});
  for (double t : options.gap_thresholds) {
    f.push_back(static_cast<double>(std::count_if(
        diff.begin(), diff.end(), [t](double x) { return x > t; })));
  }
  int relative_gaps = 0;
  for (int i = 0; i + 1 < n; ++i) {
    const double lo = std::min(r[i], r[i + 1]), hi = std::max(r[i], r[i + 1]);
    if (hi > 0 && lo / hi < options.relative_gap_ratio) ++relative_gaps;
  }
  f.push_back(relative_gaps);
  // The two smallest local minima among returns.
  int m1 = -1, m2 = -1;
  for (int i = 1; i + 1 < n; ++i) {
    if (!scan.IsReturn(i) || !(r[i] < r[i - 1] && r[i] <= r[i + 1])) continue;
    if (m1 < 0 || r[i] < r[m1]) {
      m2 = m1;
      m1 = i;
    } else if (m2 < 0 || r[i] < r[m2]) {
      m2 = i;
    }
  }
  auto point = [&](int i) {
    const double a = scan.Angle(i);
    return cv::Point2d(r[i] * std::cos(a), r[i] * std::sin(a));
  };
  if (m2 >= 0) {
    f.push_back(cv::norm(point(m1) - point(m2)));
    f.push_back(std::abs(scan.Angle(m1) - scan.Angle(m2)));
  } else {
    f.insert(f.end(), {0.0, 0.0});
  }
  int no_return = 0;
  for (int i = 0; i < n; ++i) no_return += scan.IsReturn(i) ? 0 : 1;
  f.push_back(static_cast<double>(no_return) / n);

  // P: the polygon through the sensor origin and every beam end point.
  std::vector<cv::Point2f> polygon;
  polygon.reserve(n + 1);
  polygon.emplace_back(0.f, 0.f);
  for (int i = 0; i < n; ++i) {
    const cv::Point2d p = point(i);
    polygon.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  }
  double perimeter = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    perimeter += cv::norm(polygon[(i + 1) % polygon.size()] - polygon[i]);
  }
  const cv::Moments m = cv::moments(polygon);
  const double area = std::abs(m.m00);
  double cx = 0, cy = 0, l1 = 0, l2 = 0;
  if (area > 1e-12) {
    cx = m.m10 / m.m00;
    cy = m.m01 / m.m00;
    const double a = m.mu20 / m.m00, b = m.mu11 / m.m00, c = m.mu02 / m.m00;
    const double root = std::sqrt(std::max(0.0, (a - c) * (a - c) / 4 + b * b));
    l1 = (a + c) / 2 + root;
    l2 = std::max(0.0, (a + c) / 2 - root);
  }
  const double eccentricity =
      l1 > 1e-12 ? std::sqrt(std::max(0.0, 1.0 - l2 / l1)) : 0.0;
  const double axis_ratio =
      l1 > 1e-12
          ? std::min(kMaxRatio,
                     std::sqrt(l1 / std::max(l2, l1 / (kMaxRatio * kMaxRatio))))
          : 1.0;
  std::vector<double> centroid_dist(n);
  for (int i = 0; i < n; ++i) {
    centroid_dist[i] = std::hypot(polygon[i + 1].x - cx, polygon[i + 1].y - cy);
  }
  const MeanStd cd = Moments(centroid_dist);
  f.insert(f.end(), {area, perimeter, perimeter > 0 ? area / perimeter : 0.0,
                     perimeter > 0
                         ? 4 * std::numbers::pi * area / (perimeter * perimeter)
                         : 0.0,
                     eccentricity, axis_ratio, cd.mean, cd.std});
  double hu[7] = {0, 0, 0, 0, 0, 0, 0};
  if (area > 1e-12) cv::HuMoments(m, hu);
  f.insert(f.end(), hu, hu + 7);

  std::vector<float> out(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    out[i] = std::isfinite(f[i]) ? static_cast<float>(f[i]) : 0.0f;
  }
  return out;
}

}  // namespace roomcat::baselines
