#ifndef ROOMCAT_CORE_EVAL_SEPARABILITY_H_
#define ROOMCAT_CORE_EVAL_SEPARABILITY_H_

// Diagnostics of the laser features themselves, independent of the
// dictionary and of the vote (issue 8): how far apart the categories are
// under a similarity between LMVGs (ψ, or a reference such as node count).
// If a category is not separable here, no dictionary selection or eq. (8)
// variant can recover it; if it is, the loss is in the dictionary or vote.

#include <vector>

#include "core/categorize/distribution.h"
#include "core/common/categories.h"
#include "core/common/status.h"
#include "core/eval/folds.h"
#include "core/lmvg/shape.h"

namespace roomcat::eval {

struct GraphSimilarity {
  int num_categories = 0;
  std::vector<CategoryId> room_label;  // per room, in [0, num_categories)
  std::vector<int> graph_room;         // per graph: its room
  // n×n row-major, n = graph_room.size(); higher = more alike; finite.
  std::vector<double> similarity;
  Status Validate() const;
};

// mean[c * k + d]: the mean similarity between graphs of rooms labelled c
// and graphs of rooms labelled d, over ordered pairs whose rooms lie in
// different groups (a room's, or a flat's, graphs never pair with each
// other, nor a graph with itself); NaN where there is no such pair.
Result<std::vector<double>> MeanCategorySimilarity(
    const GraphSimilarity& data, const std::vector<int>& group_of_room);

// Cross-validated 1-nearest neighbour: in every fold, each graph of a test
// room votes for the label of its most similar graph among the fold's
// training rooms (a tie splits the vote equally among the tied labels); a
// room's distribution is the mean of its graphs' votes. Unavailable for a
// room without graphs, or when the fold has no training graph.
Result<std::vector<categorize::Distribution>> NearestNeighbourCrossValidate(
    const GraphSimilarity& data, const std::vector<Fold>& folds);

// Cross-validated shape alone: in every fold a categorize::ShapeModel is
// fitted on the shapes of the training rooms' graphs, each held-out graph
// gets P(c) ∝ p(shape | c), and a room's distribution is the mean over its
// graphs. Unavailable for a room without graphs. `shape[g]` belongs to room
// `graph_room[g]`.
Result<std::vector<categorize::Distribution>> ShapeOnlyCrossValidate(
    const std::vector<lmvg::Shape>& shape, const std::vector<int>& graph_room,
    const std::vector<CategoryId>& room_label, int num_categories,
    const std::vector<Fold>& folds);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_SEPARABILITY_H_
