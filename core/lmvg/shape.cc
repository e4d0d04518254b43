#include "core/lmvg/shape.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace roomcat::lmvg {

Result<Shape> ShapeOf(const Graph& graph) {
  if (graph.empty()) return InvalidArgumentError("the LMVG has no node, so it has no shape");
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d outer = Eigen::Matrix2d::Zero();
  double weight = 0;
  auto add = [&](const Eigen::Vector2d& p, double w) {
    sum += w * p;
    outer += w * p * p.transpose();
    weight += w;
  };
  for (const Node& n : graph.nodes()) {
    for (const SubPart& s : n.subparts) {
      if (s.length > 0 && s.midpoint.allFinite()) add(s.midpoint, s.length);
    }
  }
  if (weight <= 0) {
    for (const Node& n : graph.nodes()) {
      if (n.position.allFinite()) add(n.position, 1.0);
    }
  }
  if (weight <= 0) return InvalidArgumentError("the LMVG has no finite node position");
  const Eigen::Vector2d mean = sum / weight;
  const Eigen::Matrix2d cov = outer / weight - mean * mean.transpose();
  // Eigenvalues of the symmetric 2×2 covariance, in closed form.
  const double half_trace = 0.5 * (cov(0, 0) + cov(1, 1));
  const double half_gap =
      std::sqrt(std::max(0.0, 0.25 * (cov(0, 0) - cov(1, 1)) * (cov(0, 0) - cov(1, 1)) +
                                  cov(0, 1) * cov(0, 1)));
  Shape s;
  s.major = std::max(kMinShapeSpread, std::sqrt(std::max(0.0, half_trace + half_gap)));
  s.minor = std::max(kMinShapeSpread, std::sqrt(std::max(0.0, half_trace - half_gap)));
  return s;
}

}  // namespace roomcat::lmvg
