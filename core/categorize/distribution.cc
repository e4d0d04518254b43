#include "core/categorize/distribution.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace roomcat::categorize {
namespace {

Status CheckSizes(const Distribution& d, int k, const char* what) {
  if (d.size() != k) {
    return InvalidArgumentError(std::string(what) + " has " + std::to_string(d.size()) +
                                " categories, expected " + std::to_string(k));
  }
  return Status::Ok();
}

}  // namespace

Distribution Distribution::Unavailable(int num_categories) {
  Distribution d;
  d.p.assign(num_categories, num_categories > 0 ? 1.0 / num_categories : 0.0);
  d.available = false;
  return d;
}

CategoryId Distribution::Map() const {
  if (p.empty()) return -1;
  return static_cast<CategoryId>(std::max_element(p.begin(), p.end()) - p.begin());
}

const char* LaserVoteName(LaserVote v) { return v == LaserVote::kBest ? "best" : "mean"; }

Result<LaserVote> ParseLaserVote(std::string_view name) {
  if (name == "mean") return LaserVote::kMean;
  if (name == "best") return LaserVote::kBest;
  return InvalidArgumentError("laser vote must be \"mean\" (eq. 8) or \"best\", got '" +
                              std::string(name) + "'");
}

double LaserCategoryScore(const std::vector<double>& psi, LaserVote vote) {
  if (psi.empty()) return 0.0;
  return vote == LaserVote::kBest
             ? *std::max_element(psi.begin(), psi.end())
             : std::accumulate(psi.begin(), psi.end(), 0.0) / static_cast<double>(psi.size());
}

Result<Distribution> LaserPartDistribution(const std::vector<std::vector<double>>& psi,
                                           LaserVote vote) {
  const int k = static_cast<int>(psi.size());
  if (k == 0) return InvalidArgumentError("laser vote over zero categories");
  std::vector<double> mu(k, 0.0);
  for (int i = 0; i < k; ++i) {
    for (double v : psi[i]) {
      if (!std::isfinite(v) || v < 0) {
        return InvalidArgumentError("affinity " + std::to_string(v) + " to a category " +
                                    std::to_string(i) + " exemplar is not a finite ψ ≥ 0");
      }
    }
    mu[i] = LaserCategoryScore(psi[i], vote);
  }
  const double total = std::accumulate(mu.begin(), mu.end(), 0.0);
  Distribution d;
  d.available = true;
  if (total <= 0) {
    d.p.assign(k, 1.0 / k);
    return d;
  }
  d.p.resize(k);
  for (int i = 0; i < k; ++i) d.p[i] = mu[i] / total;
  return d;
}

Result<Distribution> LaserVoteDistribution(const std::vector<std::vector<double>>& psi,
                                           LaserVote vote, double temperature) {
  if (temperature == 0) return LaserPartDistribution(psi, vote);
  std::vector<double> mu(psi.size(), -INFINITY);
  for (std::size_t c = 0; c < psi.size(); ++c) {
    if (!psi[c].empty()) mu[c] = LaserCategoryScore(psi[c], vote);
  }
  return Softmax(mu, temperature);
}

Result<Distribution> SoftVote(const std::vector<Distribution>& parts, int num_categories) {
  if (num_categories <= 0) return InvalidArgumentError("soft vote over zero categories");
  std::vector<double> sum(num_categories, 0.0);
  int voters = 0;
  for (std::size_t n = 0; n < parts.size(); ++n) {
    if (!parts[n].available) continue;
    RC_RETURN_IF_ERROR(CheckSizes(parts[n], num_categories, "a part distribution"));
    for (int i = 0; i < num_categories; ++i) sum[i] += parts[n].p[i];
    ++voters;
  }
  if (voters == 0) return Distribution::Unavailable(num_categories);
  const double total = std::accumulate(sum.begin(), sum.end(), 0.0);
  Distribution d;
  d.available = true;
  d.p.resize(num_categories);
  for (int i = 0; i < num_categories; ++i) {
    d.p[i] = total > 0 ? sum[i] / total : 1.0 / num_categories;
  }
  return d;
}

Result<Distribution> Fuse(const Distribution& laser, const Distribution& vision,
                          double laser_weight) {
  if (!(laser_weight >= 0 && laser_weight <= 1)) {
    return InvalidArgumentError("laser_weight must be in [0, 1], got " +
                                std::to_string(laser_weight));
  }
  RC_RETURN_IF_ERROR(CheckSizes(vision, laser.size(), "the vision distribution"));
  if (!laser.available && !vision.available) return Distribution::Unavailable(laser.size());
  if (!vision.available) return laser;
  if (!laser.available) return vision;
  Distribution d;
  d.available = true;
  d.p.resize(laser.size());
  for (int i = 0; i < laser.size(); ++i) {
    d.p[i] = laser_weight * laser.p[i] + (1 - laser_weight) * vision.p[i];
  }
  return d;
}

Result<Distribution> Softmax(const std::vector<double>& scores, double temperature) {
  if (scores.empty()) return InvalidArgumentError("softmax of no scores");
  if (!(temperature > 0) || !std::isfinite(temperature)) {
    return InvalidArgumentError("softmax temperature must be > 0, got " +
                                std::to_string(temperature));
  }
  double top = -INFINITY;
  for (double s : scores) {
    if (std::isnan(s)) return InvalidArgumentError("softmax score is NaN");
    top = std::max(top, s);
  }
  Distribution d;
  d.available = true;
  d.p.resize(scores.size());
  if (!std::isfinite(top)) {  // all -inf: nothing to prefer
    std::fill(d.p.begin(), d.p.end(), 1.0 / static_cast<double>(scores.size()));
    return d;
  }
  double total = 0;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    d.p[i] = std::exp((scores[i] - top) / temperature);
    total += d.p[i];
  }
  for (double& v : d.p) v /= total;
  return d;
}

}  // namespace roomcat::categorize
