#include "core/categorize/recall_balance.h"

#include <cmath>
#include <limits>
#include <string>

namespace roomcat::categorize {

Result<std::vector<double>> FitRecallBalance(const std::vector<Distribution>& rooms,
                                             const std::vector<CategoryId>& labels, int k,
                                             double std_penalty) {
  if (k <= 0) return InvalidArgumentError("recall balance: no category");
  if (!std::isfinite(std_penalty) || std_penalty < 0) {
    return InvalidArgumentError("recall balance: Std penalty " + std::to_string(std_penalty) +
                                " is not a finite number >= 0");
  }
  if (rooms.size() != labels.size()) {
    return InvalidArgumentError("recall balance: " + std::to_string(rooms.size()) +
                                " distributions for " + std::to_string(labels.size()) +
                                " labels");
  }
  // log p per usable room; categories with p = 0 stay at -inf.
  std::vector<std::vector<double>> logp;
  std::vector<CategoryId> truth;
  std::vector<int> per_category(k, 0);
  for (size_t r = 0; r < rooms.size(); ++r) {
    if (labels[r] < 0 || labels[r] >= k) {
      return InvalidArgumentError("recall balance: label " + std::to_string(labels[r]) +
                                  " outside [0, " + std::to_string(k) + ")");
    }
    if (!rooms[r].available) continue;
    if (static_cast<int>(rooms[r].p.size()) != k) {
      return InvalidArgumentError("recall balance: a distribution over " +
                                  std::to_string(rooms[r].p.size()) + " categories, not " +
                                  std::to_string(k));
    }
    std::vector<double> l(k);
    for (int c = 0; c < k; ++c)
      l[c] = rooms[r].p[c] > 0 ? std::log(rooms[r].p[c])
                               : -std::numeric_limits<double>::infinity();
    logp.push_back(std::move(l));
    truth.push_back(labels[r]);
    ++per_category[labels[r]];
  }
  std::vector<double> b(k, 0.0);
  // Msr − λ·Std of the recalls, in % (the objective; Msr alone at λ = 0).
  auto msr = [&](const std::vector<double>& bias) {
    std::vector<int> hit(k, 0);
    for (size_t r = 0; r < logp.size(); ++r) {
      int best = 0;
      for (int c = 1; c < k; ++c)
        if (logp[r][c] + bias[c] > logp[r][best] + bias[best]) best = c;
      if (best == truth[r]) ++hit[truth[r]];
    }
    std::vector<double> recall;
    for (int c = 0; c < k; ++c) {
      if (per_category[c] == 0) continue;
      recall.push_back(100.0 * hit[c] / per_category[c]);
    }
    if (recall.empty()) return 0.0;
    double mean = 0;
    for (double v : recall) mean += v;
    mean /= static_cast<double>(recall.size());
    if (std_penalty == 0 || recall.size() < 2) return mean;
    double ss = 0;
    for (double v : recall) ss += (v - mean) * (v - mean);
    return mean - std_penalty * std::sqrt(ss / static_cast<double>(recall.size() - 1));
  };
  if (!logp.empty()) {
    double current = msr(b);
    for (int round = 0; round < 10; ++round) {
      bool changed = false;
      for (int c = 0; c < k; ++c) {
        if (per_category[c] == 0) continue;  // nothing to balance it on
        double best_b = b[c], best = current;
        for (int step = -30; step <= 30; ++step) {
          const double v = 0.1 * step;
          std::vector<double> trial = b;
          trial[c] = v;
          const double m = msr(trial);
          if (m > best + 1e-9 ||
              (std::abs(m - best) <= 1e-9 && std::abs(v) < std::abs(best_b) - 1e-12)) {
            best = m;
            best_b = v;
          }
        }
        if (best_b != b[c]) {
          b[c] = best_b;
          current = best;
          changed = true;
        }
      }
      if (!changed) break;
    }
  }
  std::vector<double> w(k);
  for (int c = 0; c < k; ++c) w[c] = std::exp(b[c]);
  return w;
}

Result<Distribution> ApplyRecallBalance(const Distribution& d, const std::vector<double>& w) {
  if (!d.available) return d;
  if (d.p.size() != w.size()) {
    return InvalidArgumentError("recall balance: " + std::to_string(w.size()) +
                                " weights for a distribution over " +
                                std::to_string(d.p.size()) + " categories");
  }
  Distribution out = d;
  double sum = 0;
  for (size_t c = 0; c < out.p.size(); ++c) {
    out.p[c] *= w[c];
    sum += out.p[c];
  }
  if (sum > 0) {
    for (double& v : out.p) v /= sum;
  }
  return out;
}

}  // namespace roomcat::categorize
