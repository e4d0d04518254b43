#include "core/eval/separability.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "core/categorize/shape_model.h"

namespace roomcat::eval {

namespace {

// Every fold's rooms exist, no fold tests a room it trains on, and no room is
// tested twice; the error names the first fold that breaks it.
Status CheckFolds(const std::vector<Fold>& folds, int rooms) {
  std::vector<char> tested(rooms, 0);
  for (size_t f = 0; f < folds.size(); ++f) {
    std::vector<char> in_train(rooms, 0);
    for (int r : folds[f].train) {
      if (r < 0 || r >= rooms) {
        return InvalidArgumentError("fold " + std::to_string(f) + " trains on room " +
                                    std::to_string(r) + " of " + std::to_string(rooms));
      }
      in_train[r] = 1;
    }
    for (int r : folds[f].test) {
      if (r < 0 || r >= rooms || in_train[r]) {
        return InvalidArgumentError("fold " + std::to_string(f) + " tests room " +
                                    std::to_string(r) +
                                    (r >= 0 && r < rooms ? ", which it also trains on"
                                                         : ", which does not exist"));
      }
      if (tested[r]) {
        return InvalidArgumentError("room " + std::to_string(r) + " is tested by two folds");
      }
      tested[r] = 1;
    }
  }
  return Status::Ok();
}

}  // namespace

Status GraphSimilarity::Validate() const {
  if (num_categories < 1) return InvalidArgumentError("num_categories must be ≥ 1");
  for (size_t r = 0; r < room_label.size(); ++r) {
    if (room_label[r] < 0 || room_label[r] >= num_categories) {
      return InvalidArgumentError("room " + std::to_string(r) + " has label " +
                                  std::to_string(room_label[r]) + ", outside [0, " +
                                  std::to_string(num_categories) + ")");
    }
  }
  const size_t n = graph_room.size();
  for (size_t g = 0; g < n; ++g) {
    if (graph_room[g] < 0 || graph_room[g] >= static_cast<int>(room_label.size())) {
      return InvalidArgumentError("graph " + std::to_string(g) + " belongs to room " +
                                  std::to_string(graph_room[g]) + ", not one of the " +
                                  std::to_string(room_label.size()) + " rooms");
    }
  }
  if (similarity.size() != n * n) {
    return InvalidArgumentError("similarity has " + std::to_string(similarity.size()) +
                                " entries, expected " + std::to_string(n) + "×" +
                                std::to_string(n));
  }
  for (size_t i = 0; i < similarity.size(); ++i) {
    if (!std::isfinite(similarity[i])) {
      return InvalidArgumentError("similarity of graphs " + std::to_string(i / n) + " and " +
                                  std::to_string(i % n) + " is not finite");
    }
  }
  return Status::Ok();
}

Result<std::vector<double>> MeanCategorySimilarity(const GraphSimilarity& data,
                                                   const std::vector<int>& group_of_room) {
  RC_RETURN_IF_ERROR(data.Validate());
  if (group_of_room.size() != data.room_label.size()) {
    return InvalidArgumentError("group_of_room has " + std::to_string(group_of_room.size()) +
                                " rooms, the labels " + std::to_string(data.room_label.size()));
  }
  const int k = data.num_categories;
  const size_t n = data.graph_room.size();
  std::vector<double> sum(static_cast<size_t>(k) * k, 0.0);
  std::vector<int64_t> count(static_cast<size_t>(k) * k, 0);
  for (size_t i = 0; i < n; ++i) {
    const int ri = data.graph_room[i];
    for (size_t j = 0; j < n; ++j) {
      const int rj = data.graph_room[j];
      if (group_of_room[ri] == group_of_room[rj]) continue;
      const size_t cell = static_cast<size_t>(data.room_label[ri]) * k + data.room_label[rj];
      sum[cell] += data.similarity[i * n + j];
      ++count[cell];
    }
  }
  std::vector<double> mean(sum.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t c = 0; c < sum.size(); ++c) {
    if (count[c] > 0) mean[c] = sum[c] / static_cast<double>(count[c]);
  }
  return mean;
}

Result<std::vector<categorize::Distribution>> NearestNeighbourCrossValidate(
    const GraphSimilarity& data, const std::vector<Fold>& folds) {
  RC_RETURN_IF_ERROR(data.Validate());
  const int k = data.num_categories;
  const int rooms = static_cast<int>(data.room_label.size());
  const size_t n = data.graph_room.size();
  std::vector<std::vector<int>> graphs_of(rooms);
  for (size_t g = 0; g < n; ++g) graphs_of[data.graph_room[g]].push_back(static_cast<int>(g));
  RC_RETURN_IF_ERROR(CheckFolds(folds, rooms));
  std::vector<categorize::Distribution> out(rooms, categorize::Distribution::Unavailable(k));
  for (size_t f = 0; f < folds.size(); ++f) {
    std::vector<int> train_graphs;
    for (int r : folds[f].train) {
      train_graphs.insert(train_graphs.end(), graphs_of[r].begin(), graphs_of[r].end());
    }
    for (int r : folds[f].test) {
      if (graphs_of[r].empty() || train_graphs.empty()) continue;
      std::vector<double> votes(k, 0.0);
      for (int g : graphs_of[r]) {
        double best = -std::numeric_limits<double>::infinity();
        std::vector<double> tied(k, 0.0);
        for (int h : train_graphs) {
          const double s = data.similarity[static_cast<size_t>(g) * n + h];
          const CategoryId c = data.room_label[data.graph_room[h]];
          if (s > best) {
            best = s;
            std::fill(tied.begin(), tied.end(), 0.0);
            tied[c] = 1.0;
          } else if (s == best) {
            tied[c] = 1.0;
          }
        }
        double ties = 0;
        for (double t : tied) ties += t;
        for (int c = 0; c < k; ++c) votes[c] += tied[c] / ties;
      }
      categorize::Distribution d;
      d.available = true;
      d.p.resize(k);
      for (int c = 0; c < k; ++c) d.p[c] = votes[c] / static_cast<double>(graphs_of[r].size());
      out[r] = std::move(d);
    }
  }
  return out;
}

Result<std::vector<categorize::Distribution>> ShapeOnlyCrossValidate(
    const std::vector<lmvg::Shape>& shape, const std::vector<int>& graph_room,
    const std::vector<CategoryId>& room_label, int num_categories,
    const std::vector<Fold>& folds) {
  if (shape.size() != graph_room.size()) {
    return InvalidArgumentError(std::to_string(shape.size()) + " shapes for " +
                                std::to_string(graph_room.size()) + " graphs");
  }
  const int rooms = static_cast<int>(room_label.size());
  std::vector<std::vector<int>> graphs_of(rooms);
  for (size_t g = 0; g < graph_room.size(); ++g) {
    if (graph_room[g] < 0 || graph_room[g] >= rooms) {
      return InvalidArgumentError("graph " + std::to_string(g) + " belongs to room " +
                                  std::to_string(graph_room[g]) + ", not one of the " +
                                  std::to_string(rooms) + " rooms");
    }
    graphs_of[graph_room[g]].push_back(static_cast<int>(g));
  }
  const int k = num_categories;
  RC_RETURN_IF_ERROR(CheckFolds(folds, rooms));
  std::vector<categorize::Distribution> out(rooms, categorize::Distribution::Unavailable(k));
  categorize::Distribution uniform;
  uniform.available = true;
  uniform.p.assign(k, 1.0 / k);
  for (size_t f = 0; f < folds.size(); ++f) {
    std::vector<lmvg::Shape> train;
    std::vector<CategoryId> labels;
    for (int r : folds[f].train) {
      for (int g : graphs_of[r]) {
        train.push_back(shape[g]);
        labels.push_back(room_label[r]);
      }
    }
    if (train.empty()) continue;
    RC_ASSIGN_OR_RETURN(categorize::ShapeModel model,
                        categorize::ShapeModel::Fit(train, labels, k));
    for (int r : folds[f].test) {
      if (graphs_of[r].empty()) continue;
      categorize::Distribution room;
      room.available = true;
      room.p.assign(k, 0.0);
      for (int g : graphs_of[r]) {
        RC_ASSIGN_OR_RETURN(std::vector<double> ll, model.LogLikelihood(shape[g]));
        RC_ASSIGN_OR_RETURN(categorize::Distribution d,
                            categorize::WithShapeLikelihood(uniform, ll));
        for (int c = 0; c < k; ++c) room.p[c] += d.p[c] / graphs_of[r].size();
      }
      out[r] = std::move(room);
    }
  }
  return out;
}

}  // namespace roomcat::eval
