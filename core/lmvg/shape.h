#ifndef ROOMCAT_CORE_LMVG_SHAPE_H_
#define ROOMCAT_CORE_LMVG_SHAPE_H_

// A graph-level shape summary of an LMVG (issue 8): the spread of the wall
// that its parts saw along the two principal axes. A corridor is long and
// narrow; ψ sees that only through node and edge attributes, and an eq. (8)
// vote over a few dissimilar corridor exemplars loses it.

#include "core/common/status.h"
#include "core/lmvg/lmvg.h"

namespace roomcat::lmvg {

struct Shape {
  // Standard deviations (metres) of the wall points along the principal axes,
  // major ≥ minor > 0. Wall points are the layer-1 sub-part midpoints weighted
  // by their length (the node positions, weighted equally, for a graph
  // without sub-parts).
  double major = 0;
  double minor = 0;
};

// The smallest spread reported (metres): a graph whose wall points lie on
// one line still gets a finite log-spread.
inline constexpr double kMinShapeSpread = 0.01;

// InvalidArgument for a graph without nodes.
Result<Shape> ShapeOf(const Graph& graph);

}  // namespace roomcat::lmvg

#endif  // ROOMCAT_CORE_LMVG_SHAPE_H_
