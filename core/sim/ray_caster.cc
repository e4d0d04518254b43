#include "core/sim/ray_caster.h"

#include <cmath>
#include <limits>

#include "core/common/options.h"

namespace roomcat::sim {

Status RayCasterOptions::Validate() const {
  return CheckPositive("ray_caster.cell_size_m", cell_size_m);
}

Result<RayCaster> RayCaster::Create(std::vector<Segment> segments,
                                    const RayCasterOptions& options) {
  RC_RETURN_IF_ERROR(options.Validate());
  RayCaster rc;
  rc.cell_ = options.cell_size_m;
  if (segments.empty()) return rc;
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0,
         y1 = -x0;
  for (const auto& s : segments) {
    for (const Vec2& p : {s.a, s.b}) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
        return InvalidArgumentError("segment with a non-finite endpoint");
      }
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y);
      x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
    }
  }
  rc.x0_ = x0 - rc.cell_;
  rc.y0_ = y0 - rc.cell_;
  rc.nx_ = static_cast<int>(std::ceil((x1 - rc.x0_) / rc.cell_)) + 2;
  rc.ny_ = static_cast<int>(std::ceil((y1 - rc.y0_) / rc.cell_)) + 2;
  constexpr int64_t kMaxCells = 16'000'000;
  if (static_cast<int64_t>(rc.nx_) * rc.ny_ > kMaxCells) {
    return InvalidArgumentError(
        "segments span too large an area for cell size " +
        FormatOptionValue(rc.cell_));
  }
  // Insert each segment into every cell its bounding box touches, after a
  // cheap exact test (segment vs cell box by separating axis on the normal).
  std::vector<std::vector<int>> cells(static_cast<size_t>(rc.nx_) * rc.ny_);
  for (int i = 0; i < static_cast<int>(segments.size()); ++i) {
    const Segment& s = segments[static_cast<size_t>(i)];
    const int cx0 =
        static_cast<int>((std::min(s.a.x, s.b.x) - rc.x0_) / rc.cell_);
    const int cx1 =
        static_cast<int>((std::max(s.a.x, s.b.x) - rc.x0_) / rc.cell_);
    const int cy0 =
        static_cast<int>((std::min(s.a.y, s.b.y) - rc.y0_) / rc.cell_);
    const int cy1 =
        static_cast<int>((std::max(s.a.y, s.b.y) - rc.y0_) / rc.cell_);
    const Vec2 d = s.b - s.a;
    for (int cy = cy0; cy <= cy1; ++cy) {
      for (int cx = cx0; cx <= cx1; ++cx) {
        const double bx = rc.x0_ + cx * rc.cell_, by = rc.y0_ + cy * rc.cell_;
        // Signs of the cell corners relative to the segment's line.
        int pos = 0, neg = 0;
        for (int k = 0; k < 4; ++k) {
          const Vec2 c{bx + (k & 1) * rc.cell_, by + (k >> 1) * rc.cell_};
          const double side = d.Cross(c - s.a);
          pos += side >= 0;
          neg += side <= 0;
        }
        if (pos == 0 || neg == 0) continue;
        cells[static_cast<size_t>(cy) * rc.nx_ + cx].push_back(i);
      }
    }
  }
  rc.cell_start_.resize(cells.size() + 1, 0);
  for (size_t c = 0; c < cells.size(); ++c) {
    rc.cell_start_[c + 1] =
        rc.cell_start_[c] + static_cast<int>(cells[c].size());
  }
  rc.cell_items_.reserve(static_cast<size_t>(rc.cell_start_.back()));
  for (const auto& c : cells)
    rc.cell_items_.insert(rc.cell_items_.end(), c.begin(), c.end());
  rc.segments_ = std::move(segments);
  return rc;
}

double RayCaster::HitDistance(const Segment& s, const Vec2& o,
                              const Vec2& d) const {
  const Vec2 e = s.b - s.a;
  const double denom = d.Cross(e);
  if (std::abs(denom) < 1e-12) return -1.0;  // parallel
  const Vec2 w = s.a - o;
  const double t = w.Cross(e) / denom;
  const double u = w.Cross(d) / denom;
  if (t < 0.0 || u < 0.0 || u > 1.0) return -1.0;
  return t;
}

double RayCaster::CastBruteForce(const Vec2& origin, double angle,
                                 double max_range, int* hit) const {
  const Vec2 d{std::cos(angle), std::sin(angle)};
  double best = -1.0;
  int best_k = -1;
  for (size_t k = 0; k < segments_.size(); ++k) {
    const double t = HitDistance(segments_[k], origin, d);
    if (t >= 0 && t <= max_range && (best < 0 || t < best)) {
      best = t;
      best_k = static_cast<int>(k);
    }
  }
  if (hit != nullptr) *hit = best_k;
  return best;
}

double RayCaster::Cast(const Vec2& origin, double angle, double max_range,
                       int* hit) const {
  if (hit != nullptr) *hit = -1;
  if (segments_.empty()) return -1.0;
  const Vec2 d{std::cos(angle), std::sin(angle)};
  // Clip the ray start into the grid (origins outside the grid see nothing
  // until they enter it; for rooms inside a plan this never happens).
  double fx = (origin.x - x0_) / cell_, fy = (origin.y - y0_) / cell_;
  int cx = static_cast<int>(std::floor(fx)),
      cy = static_cast<int>(std::floor(fy));
  if (cx < 0 || cy < 0 || cx >= nx_ || cy >= ny_)
    return CastBruteForce(origin, angle, max_range, hit);
  const int step_x = d.x > 0 ? 1 : -1, step_y = d.y > 0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double dt_x = d.x != 0 ? cell_ / std::abs(d.x) : kInf;
  const double dt_y = d.y != 0 ? cell_ / std::abs(d.y) : kInf;
  double t_x =
      d.x != 0 ? ((d.x > 0 ? (cx + 1 - fx) : (fx - cx)) * cell_) / std::abs(d.x)
               : kInf;
  double t_y =
      d.y != 0 ? ((d.y > 0 ? (cy + 1 - fy) : (fy - cy)) * cell_) / std::abs(d.y)
               : kInf;
  double best = kInf;
  int best_k = -1;
  while (true) {
    const size_t c = static_cast<size_t>(cy) * nx_ + cx;
    for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      const int item = cell_items_[static_cast<size_t>(k)];
      const double t =
          HitDistance(segments_[static_cast<size_t>(item)], origin, d);
      if (t >= 0 && t < best) {
        best = t;
        best_k = item;
      }
    }
    const double t_exit = std::min(t_x, t_y);
    if (best <= t_exit || t_exit > max_range) break;
    if (t_x < t_y) {
      cx += step_x;
      t_x += dt_x;
    } else {
      cy += step_y;
      t_y += dt_y;
    }
    if (cx < 0 || cy < 0 || cx >= nx_ || cy >= ny_) break;
  }
  if (best > max_range) return -1.0;
  if (hit != nullptr) *hit = best_k;
  return best;
}

}  // namespace roomcat::sim
