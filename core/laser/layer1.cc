#include "core/laser/layer1.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/common/options.h"
#include "core/laser/pose2.h"

namespace roomcat::laser {
namespace {

// Least-squares line through pts[lo..hi] (total least squares: the principal
// axis of the point scatter), returned as the fragment spanning pts[s..e] in
// chain order. lo <= s and hi >= e: the fit may lean on a little support
// beyond the fragment, which steadies its direction against range noise.
Fragment FitFragment(const std::vector<Eigen::Vector2d>& pts, int lo, int hi,
                     int s, int e) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (int k = lo; k <= hi; ++k) mean += pts[k];
  mean /= (hi - lo + 1);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (int k = lo; k <= hi; ++k) {
    const Eigen::Vector2d d = pts[k] - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Eigen::Vector2d dir = eig.eigenvectors().col(1);  // largest eigenvalue
  if (dir.dot(pts[e] - pts[s]) < 0) dir = -dir;     // keep chain order
  // Midpoint of the span the points cover along the fitted line.
  const double t0 = (pts[s] - mean).dot(dir);
  const double t1 = (pts[e] - mean).dot(dir);
  Fragment f;
  f.midpoint = mean + 0.5 * (t0 + t1) * dir;
  f.direction = dir;
  Eigen::Vector2d n(-dir.y(), dir.x());
  if (n.dot(-f.midpoint) < 0) n = -n;  // the sensor sits at the scan origin
  f.normal = n;
  return f;
}

}  // namespace

Status Layer1Options::Validate() const {
  RC_RETURN_IF_ERROR(
      CheckPositive("layer1.chain_break_jump", chain_break_jump));
  RC_RETURN_IF_ERROR(CheckPositive("layer1.fragment_length", fragment_length));
  RC_RETURN_IF_ERROR(CheckRange("layer1.fit_support", fit_support, 0.0, 10.0));
  RC_RETURN_IF_ERROR(CheckRange("layer1.min_points_per_fragment",
                                min_points_per_fragment, 2, 1000));
  RC_RETURN_IF_ERROR(
      CheckRange("layer1.max_gap_beams", max_gap_beams, 0, 1000));
  RC_RETURN_IF_ERROR(
      CheckRange("layer1.canonical_beams", canonical_beams, 2, 100000));
  RC_RETURN_IF_ERROR(CheckRange("layer1.canonical_angle_increment",
                                canonical_angle_increment, 1e-5, 1.0));
  RC_RETURN_IF_ERROR(
      CheckPositive("layer1.canonical_range_max", canonical_range_max));
  if (canonical_beams * canonical_angle_increment >
      2.0 * std::numbers::pi + 1e-9) {
    return InvalidArgumentError(
        "layer1.canonical_beams * canonical_angle_increment exceeds 2*pi");
  }
  return CheckRange("layer1.orientation_bins", orientation_bins, 1, 360);
}

int OrientationBin(const Eigen::Vector2d& normal, int bins) {
  double a = std::atan2(normal.y(), normal.x());
  if (a < 0) a += 2.0 * std::numbers::pi;
  const int b = static_cast<int>(a / (2.0 * std::numbers::pi) * bins);
  return std::clamp(b, 0, bins - 1);
}

double InteriorTurn(const Eigen::Vector2d& dir_a,
                    const Eigen::Vector2d& normal_a,
                    const Eigen::Vector2d& dir_b) {
  const double cross = dir_a.x() * dir_b.y() - dir_a.y() * dir_b.x();
  const double theta = std::atan2(cross, dir_a.dot(dir_b));
  // Normal on the left of travel: a left turn bends toward it.
  const double side = dir_a.x() * normal_a.y() - dir_a.y() * normal_a.x();
  return side >= 0 ? theta : -theta;
}

double Curvature(const std::vector<const Fragment*>& fragments) {
  double sum = 0.0;
  for (std::size_t k = 1; k < fragments.size(); ++k) {
    sum += InteriorTurn(fragments[k - 1]->direction, fragments[k - 1]->normal,
                        fragments[k]->direction);
  }
  return std::clamp(sum / std::numbers::pi, -1.0, 1.0);
}

bool NeedsResampling(const ScanView& scan, const Layer1Options& o) {
  if (!o.resample) return false;
  const double inc = o.canonical_angle_increment;
  const double half = 0.5 * (o.canonical_beams - 1) * inc;
  const double step = std::abs(scan.angle_increment);
  const double lo = std::min(scan.Angle(0), scan.Angle(scan.size() - 1));
  const double hi = std::max(scan.Angle(0), scan.Angle(scan.size() - 1));
  // A field of view up to 1° wider on a side is the same laser mounted or
  // rounded a little differently (the test fixtures start at −120°).
  const double slack = std::max(0.5 * inc, std::numbers::pi / 180.0);
  return std::abs(step - inc) > 0.02 * inc || lo < -half - slack ||
         hi > half + slack || scan.range_max > o.canonical_range_max * 1.001;
}

void ResampleToCanonical(const ScanView& scan, const Layer1Options& o,
                         CanonicalScan* out) {
  const double inc = o.canonical_angle_increment;
  const double half = 0.5 * (o.canonical_beams - 1) * inc;
  const float none = std::numeric_limits<float>::quiet_NaN();
  out->ranges.assign(static_cast<std::size_t>(o.canonical_beams), none);
  const int n = scan.size();
  auto range_of = [&](int i) -> double {
    return scan.IsReturn(i) ? scan.ranges[static_cast<std::size_t>(i)] : -1.0;
  };
  for (int k = 0; k < o.canonical_beams; ++k) {
    const double theta = -half + k * inc;
    // Position of θ among the source beams (the step may be negative).
    const double u = (theta - scan.angle_min) / scan.angle_increment;
    if (u < -0.5 || u > n - 0.5) continue;  // outside the field of view
    const int i0 = std::clamp(static_cast<int>(std::floor(u)), 0, n - 1);
    const int i1 = std::min(i0 + 1, n - 1);
    const double f = std::clamp(u - i0, 0.0, 1.0);
    const double r0 = range_of(i0), r1 = range_of(i1);
    double r = -1.0;
    if (r0 > 0 && r1 > 0 && std::abs(r1 - r0) <= o.chain_break_jump) {
      r = r0 + f * (r1 - r0);
    } else {
      r = f < 0.5 ? r0 : r1;
    }
    if (r > 0 && r <= o.canonical_range_max) {
      out->ranges[static_cast<std::size_t>(k)] = static_cast<float>(r);
    }
  }
  out->view.angle_min = -half;
  out->view.angle_increment = inc;
  out->view.range_min = scan.range_min;
  out->view.range_max = std::max(
      std::min(scan.range_max, o.canonical_range_max), scan.range_min + 1e-6);
  out->view.ranges = out->ranges;
}

Result<std::vector<Fragment>> ExtractLayer1(const ScanView& input,
                                            const Layer1Options& options) {
  RC_RETURN_IF_ERROR(options.Validate());
  RC_RETURN_IF_ERROR(input.Validate());
  // docs/spec.md §4.2: one beam pattern in, whatever the laser.
  CanonicalScan canonical;
  const bool resampled = input.size() > 0 && NeedsResampling(input, options);
  if (resampled) ResampleToCanonical(input, options, &canonical);
  const ScanView& scan = resampled ? canonical.view : input;
  std::vector<Fragment> out;
  std::vector<Eigen::Vector2d> chain;
  chain.reserve(scan.ranges.size());
  int chain_id = 0;
  const double len2 = options.fragment_length * options.fragment_length;
  const double support2 = options.fit_support * options.fit_support;

  auto cut_chain = [&]() {
    int index_in_chain = 0;
    bool emitted = false;
    const int m = static_cast<int>(chain.size());
    int s = 0;
    while (s + options.min_points_per_fragment - 1 < m) {
      // Extend while the chord from the first point stays within the length:
      // chord length is robust to range noise, arc length is not.
      int e = s;
      while (e + 1 < m && (chain[e + 1] - chain[s]).squaredNorm() <= len2) ++e;
      if (e - s + 1 < options.min_points_per_fragment) {
        // Too sparse here (grazing incidence): drop the point; the fragments
        // on either side are no longer adjacent, so they go to new chains.
        ++s;
        if (emitted) {
          ++chain_id;
          index_in_chain = 0;
          emitted = false;
        }
        continue;
      }
      int lo = s, hi = e;
      while (lo > 0 && (chain[lo - 1] - chain[s]).squaredNorm() <= support2)
        --lo;
      while (hi + 1 < m && (chain[hi + 1] - chain[e]).squaredNorm() <= support2)
        ++hi;
      Fragment f = FitFragment(chain, lo, hi, s, e);
      f.length = options.fragment_length;
      f.orientation_bin = OrientationBin(f.normal, options.orientation_bins);
      f.chain = chain_id;
      f.index_in_chain = index_in_chain++;
      out.push_back(f);
      emitted = true;
      s = e;  // fragments share their boundary beam: the contour stays covered
    }
    if (emitted) ++chain_id;
    chain.clear();
  };

  // docs/spec.md §4.1: a short run of no-returns (a lost beam, a dark or
  // glossy patch) is bridged; a longer one, or a jump between the returns
  // either side beyond what the missing beams explain, ends the chain.
  const double step = std::abs(scan.angle_increment);
  int gap = 0;  // no-return beams since the chain's last point
  for (int i = 0; i < scan.size(); ++i) {
    if (!scan.IsReturn(i)) {
      if (++gap > options.max_gap_beams) cut_chain();
      continue;
    }
    const Eigen::Vector2d p = scan.Point(i);
    if (!chain.empty()) {
      double allowed = options.chain_break_jump;
      if (gap > 0) {
        const double r = 0.5 * (p.norm() + chain.back().norm());
        allowed += gap * r * step;
      }
      if ((p - chain.back()).norm() > allowed) cut_chain();
    }
    gap = 0;
    chain.push_back(p);
  }
  cut_chain();
  return out;
}

}  // namespace roomcat::laser
