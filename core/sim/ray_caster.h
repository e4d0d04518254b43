#ifndef ROOMCAT_CORE_SIM_RAY_CASTER_H_
#define ROOMCAT_CORE_SIM_RAY_CASTER_H_

// Ray casting against line segments through a uniform grid index: a ray
// walks the grid cells it crosses (Amanatides & Woo) and tests only the
// segments stored in those cells, stopping at the first cell whose exit lies
// beyond the nearest hit. Cost per ray ~ cells crossed, not segments.

#include <vector>

#include "core/common/status.h"
#include "core/sim/geometry.h"

namespace roomcat::sim {

struct RayCasterOptions {
  double cell_size_m = 0.5;  // grid cell edge

  Status Validate() const;
};

class RayCaster {
 public:
  // An empty caster (every ray misses).
  RayCaster() = default;
  static Result<RayCaster> Create(std::vector<Segment> segments,
                                  const RayCasterOptions& options = {});

  // Distance from `origin` along unit direction (cos a, sin a) to the nearest
  // segment, or a negative value when nothing is hit within max_range.
  // `hit`, when given, gets the index into segments() of the segment hit
  // (-1 when none).
  double Cast(const Vec2& origin, double angle, double max_range,
              int* hit = nullptr) const;

  // The same by testing every segment (the reference for tests).
  double CastBruteForce(const Vec2& origin, double angle, double max_range,
                        int* hit = nullptr) const;

  const std::vector<Segment>& segments() const { return segments_; }

 private:
  double HitDistance(const Segment& s, const Vec2& o, const Vec2& d) const;

  std::vector<Segment> segments_;
  double cell_ = 0.5;
  double x0_ = 0.0, y0_ = 0.0;
  int nx_ = 0, ny_ = 0;
  std::vector<int> cell_start_;  // CSR: segments of cell c are
  std::vector<int>
      cell_items_;  // cell_items_[cell_start_[c] .. cell_start_[c+1])
};

}  // namespace roomcat::sim

#endif  // ROOMCAT_CORE_SIM_RAY_CASTER_H_
