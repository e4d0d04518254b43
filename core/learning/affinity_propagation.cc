#include "core/learning/affinity_propagation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/common/options.h"
#include "core/common/thread_pool.h"
#include "core/learning/seeded_random.h"

namespace roomcat::learning {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// Linear-interpolation quantile of `v` (sorted in place).
double Quantile(std::vector<double>& v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// AP on one category's n×n similarity matrix s (row-major; diagonal filled
// here with the preference). Returns local exemplar indices.
std::vector<int> RunOneCategory(std::vector<double> s, int n,
                                const AffinityPropagationOptions& options,
                                SplitMix64& rng, ThreadPool* pool,
                                ApCategoryReport* report) {
  auto at = [n](std::vector<double>& m, int i, int k) -> double& {
    return m[static_cast<size_t>(i) * n + k];
  };
  std::vector<double> off;
  off.reserve(static_cast<size_t>(n) * (n - 1));
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      if (i != k) off.push_back(at(s, i, k));
    }
  }
  double lo = *std::min_element(off.begin(), off.end());
  double hi = *std::max_element(off.begin(), off.end());
  report->preference = Quantile(off, options.preference_quantile);
  for (int i = 0; i < n; ++i) at(s, i, i) = report->preference;
  const double scale = options.tie_noise * (hi > lo ? hi - lo : 1.0);
  for (double& v : s) v += scale * rng.UniformDouble();

  const double lambda = options.damping;
  std::vector<double> r(s.size(), 0.0), a(s.size(), 0.0);
  std::vector<double> col(static_cast<size_t>(n));
  std::vector<char> exemplar(n, 0);
  int stable = 0;
  bool converged = false;
  int it = 0;
  // Each pass splits its rows (the column sums: their columns) into blocks
  // run on `pool`; every entry is computed by one thread in the order a
  // single thread would use, so the result does not depend on the threads.
  constexpr int kBlock = 64;
  const size_t blocks = static_cast<size_t>((n + kBlock - 1) / kBlock);
  const auto block_range = [n](size_t b) {
    const int begin = static_cast<int>(b) * kBlock;
    return std::pair<int, int>{begin, std::min(n, begin + kBlock)};
  };
  for (; it < options.max_iterations; ++it) {
    // Responsibilities: r(i,k) = s(i,k) − max_{k'≠k} (a(i,k') + s(i,k')).
    ParallelFor(pool, blocks, [&](size_t b) {
      const auto [begin, end] = block_range(b);
      for (int i = begin; i < end; ++i) {
        const double* si = &s[static_cast<size_t>(i) * n];
        const double* ai = &a[static_cast<size_t>(i) * n];
        double* ri = &r[static_cast<size_t>(i) * n];
        double max1 = kNegInf, max2 = kNegInf;
        int arg1 = -1;
        for (int k = 0; k < n; ++k) {
          const double v = ai[k] + si[k];
          if (v > max1) {
            max2 = max1;
            max1 = v;
            arg1 = k;
          } else if (v > max2) {
            max2 = v;
          }
        }
        for (int k = 0; k < n; ++k) {
          const double update = si[k] - (k == arg1 ? max2 : max1);
          ri[k] = lambda * ri[k] + (1 - lambda) * update;
        }
      }
    });
    // Availabilities: a(i,k) = min(0, r(k,k) + Σ_{i'∉{i,k}} max(0, r(i',k)));
    // a(k,k) = Σ_{i'≠k} max(0, r(i',k)). The column sums walk the rows in
    // order (i' = 0, 1, …) within a block of columns: a plain column walk of
    // an n×n matrix misses the cache at every step once n is a few thousand.
    ParallelFor(pool, blocks, [&](size_t b) {
      const auto [begin, end] = block_range(b);
      for (int k = begin; k < end; ++k) col[k] = at(r, k, k);
      for (int i = 0; i < n; ++i) {
        const double* ri = &r[static_cast<size_t>(i) * n];
        for (int k = begin; k < end; ++k) {
          if (i != k) col[k] += std::max(0.0, ri[k]);
        }
      }
    });
    ParallelFor(pool, blocks, [&](size_t b) {
      const auto [begin, end] = block_range(b);
      for (int i = begin; i < end; ++i) {
        const double* ri = &r[static_cast<size_t>(i) * n];
        double* ai = &a[static_cast<size_t>(i) * n];
        for (int k = 0; k < n; ++k) {
          const double update =
              i == k ? col[k] - ri[k] : std::min(0.0, col[k] - std::max(0.0, ri[k]));
          ai[k] = lambda * ai[k] + (1 - lambda) * update;
        }
      }
    });
    bool same = true;
    int count = 0;
    for (int k = 0; k < n; ++k) {
      const char e = at(a, k, k) + at(r, k, k) > 0 ? 1 : 0;
      same = same && e == exemplar[k];
      exemplar[k] = e;
      count += e;
    }
    stable = same ? stable + 1 : 1;
    if (count > 0 && stable >= options.convergence_iterations) {
      converged = true;
      ++it;
      break;
    }
  }
  report->converged = converged;
  report->iterations = it;

  std::vector<int> out;
  for (int k = 0; k < n; ++k) {
    if (exemplar[k]) out.push_back(k);
  }
  if (out.empty()) {
    int best = 0;
    for (int k = 1; k < n; ++k) {
      if (at(a, k, k) + at(r, k, k) > at(a, best, best) + at(r, best, best))
        best = k;
    }
    out.push_back(best);
    report->fallback_exemplar = true;
  }
  report->exemplars = static_cast<int>(out.size());
  return out;
}

}  // namespace

Status AffinityPropagationOptions::Validate() const {
  return FirstError(
      {CheckRange("affinity_propagation.damping", damping, 0.5, 0.9),
       CheckRange("affinity_propagation.max_iterations", max_iterations, 1,
                  1e9),
       CheckRange("affinity_propagation.convergence_iterations",
                  convergence_iterations, 1, 1e9),
       CheckRange("affinity_propagation.preference_quantile",
                  preference_quantile, 0, 1),
       CheckRange("affinity_propagation.tie_noise", tie_noise, 0, 1e-3)});
}

Result<AffinityPropagationResult> RunAffinityPropagation(
    AffinityProvider& psi, const CategoryMembers& elements,
    const AffinityPropagationOptions& options, ThreadPool* pool) {
  RC_RETURN_IF_ERROR(options.Validate());
  RC_RETURN_IF_ERROR(
      ValidateMembers(elements, psi.size(), "affinity propagation"));
  const int64_t lookups_before = psi.stats().lookups;
  SplitMix64 rng(options.seed);
  AffinityPropagationResult result;
  result.exemplars.names = elements.names;
  result.exemplars.members.resize(elements.num_categories());
  result.categories.resize(elements.num_categories());
  result.all_converged = true;
  for (int j = 0; j < elements.num_categories(); ++j) {
    const std::vector<ElementId>& ids = elements.members[j];
    const int n = static_cast<int>(ids.size());
    ApCategoryReport& report = result.categories[j];
    if (n == 1) {  // nothing to pass messages between
      report.converged = true;
      report.exemplars = 1;
      result.exemplars.members[j] = ids;
      continue;
    }
    std::vector<double> s(static_cast<size_t>(n) * n, 0.0);
    std::vector<Status> errors(n);
    ParallelFor(pool, n, [&](size_t i) {
      std::vector<ElementId> ys;
      for (int k = 0; k < n; ++k) {
        if (k != static_cast<int>(i)) ys.push_back(ids[k]);
      }
      std::vector<double> vals(ys.size());
      errors[i] = psi.Affinities(ids[i], ys, vals);
      if (!errors[i].ok()) return;
      for (int k = 0, m = 0; k < n; ++k) {
        if (k != static_cast<int>(i)) s[i * n + k] = vals[m++];
      }
    });
    for (const Status& e : errors) {
      if (!e.ok())
        return e.WithContext("affinity propagation, " + elements.Label(j));
    }
    for (int l : RunOneCategory(std::move(s), n, options, rng, pool, &report)) {
      result.exemplars.members[j].push_back(ids[l]);
    }
    std::sort(result.exemplars.members[j].begin(),
              result.exemplars.members[j].end());
    result.all_converged = result.all_converged && report.converged;
  }
  result.affinity_lookups = psi.stats().lookups - lookups_before;
  return result;
}

}  // namespace roomcat::learning
