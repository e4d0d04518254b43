#include "core/baselines/training_set.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace roomcat::baselines {

Status ValidateTrainingRooms(const std::vector<categorize::TrainingRoom>& rooms,
                             const CategorySet& categories, const char* what) {
  const std::string w(what);
  if (categories.empty())
    return InvalidArgumentError(w + ": empty category set");
  if (rooms.empty()) return InvalidArgumentError(w + ": no training rooms");
  std::vector<bool> seen(categories.size(), false);
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    if (rooms[i].session == nullptr) {
      return InvalidArgumentError(w + ": training room " + std::to_string(i) +
                                  " has no session");
    }
    const CategoryId c = rooms[i].category;
    if (c < 0 || c >= categories.size()) {
      return InvalidArgumentError(w + ": training room " + std::to_string(i) +
                                  " ('" + rooms[i].session->session_id +
                                  "') has category id " + std::to_string(c) +
                                  ", the category set has " +
                                  std::to_string(categories.size()));
    }
    seen[c] = true;
  }
  const auto distinct = std::count(seen.begin(), seen.end(), true);
  if (distinct < 2) {
    return InvalidArgumentError(w + ": training rooms cover " +
                                std::to_string(distinct) +
                                " category; a classifier needs at least two");
  }
  return Status::Ok();
}

Result<std::vector<CategoryId>> TrainableCategories(
    const std::vector<CategoryId>& labels, const CategorySet& categories,
    const char* what) {
  std::vector<bool> seen(categories.size(), false);
  for (CategoryId c : labels) seen[c] = true;
  std::vector<CategoryId> out;
  for (CategoryId c = 0; c < categories.size(); ++c) {
    if (seen[c]) out.push_back(c);
  }
  if (out.size() < 2) {
    return FailedPreconditionError(
        std::string(what) + ": only " + std::to_string(out.size()) +
        " category keeps a usable training room (rooms whose scans are all "
        "no-return or "
        "give no features are skipped); at least two are needed");
  }
  return out;
}

std::vector<float> OneVsRestWeights(const std::vector<float>& base,
                                    const std::vector<CategoryId>& labels,
                                    CategoryId positive, bool balance) {
  double pos = 0, neg = 0;
  for (std::size_t i = 0; i < base.size(); ++i) {
    (labels[i] == positive ? pos : neg) += base[i];
  }
  std::vector<float> w(base.size());
  const double total = pos + neg;
  for (std::size_t i = 0; i < base.size(); ++i) {
    const bool is_pos = labels[i] == positive;
    const double scale = balance ? 1.0 / (is_pos ? pos : neg) : 2.0 / total;
    w[i] = static_cast<float>(base[i] * scale);
  }
  return w;
}

std::vector<int> PickScans(int n, int stride, int max_scans) {
  std::vector<int> picked;
  for (int i = 0; i < n; i += std::max(1, stride)) picked.push_back(i);
  if (max_scans <= 0 || static_cast<int>(picked.size()) <= max_scans)
    return picked;
  std::vector<int> even(max_scans);
  for (int k = 0; k < max_scans; ++k) {
    even[k] = picked[static_cast<std::size_t>(k) * picked.size() / max_scans];
  }
  return even;
}

std::vector<double> Uniform(int num_categories) {
  return std::vector<double>(num_categories, 1.0 / num_categories);
}

std::vector<double> Normalized(std::vector<double> p,
                               const std::vector<CategoryId>& support) {
  const double sum = std::accumulate(p.begin(), p.end(), 0.0);
  if (sum > 0 && std::isfinite(sum)) {
    for (double& v : p) v /= sum;
    return p;
  }
  if (support.empty()) return Uniform(static_cast<int>(p.size()));
  std::fill(p.begin(), p.end(), 0.0);
  for (CategoryId c : support) p[c] = 1.0 / support.size();
  return p;
}

}  // namespace roomcat::baselines
