// Dictionary learning benchmarks (issue 5, SPEC §9). Single-threaded (no
// pool): the targets are "on one core".
//   MCABE-core on n = 300, 1000, 3000 elements in 6 overlapping Gaussian
//   categories with precomputed (dense) RBF affinities: time, lookups.
//   The mini-batch wrapper on 3000 elements with an uncached source: peak
//   cached affinity pairs vs. batch size (target: never more than one
//   batch's pairs, b(b-1)/2).
//   Affinity Propagation on the same data, for comparison.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>

#include "core/common/thread_pool.h"
#include "core/learning/affinity_propagation.h"
#include "core/learning/mcabe.h"
#include "core/learning/minibatch.h"
#include "tests/core/learning/learning_test_data.h"

namespace roomcat::learning {
namespace {

constexpr int kCategories = 6;
constexpr double kSpread = 3.0;  // ring radius: neighbouring categories overlap
constexpr double kSigma = 1.0;   // RBF width
constexpr uint64_t kDataSeed = 42;

testing::PointSet Data(int n) {
  return testing::MakePoints(
      testing::RingBlobs(kCategories, n / kCategories, kSpread), kDataSeed);
}

void BM_McabeCore(benchmark::State& state) {
  const testing::PointSet p = Data(static_cast<int>(state.range(0)));
  auto psi = testing::DenseRbf(p, kSigma);
  const CategoryMembers elements = testing::Members(p);
  McabeResult last;
  int64_t lookups = 0;
  for (auto _ : state) {
    auto r = RunMcabeCore(*psi, elements);
    if (!r.ok()) {
      state.SkipWithError(r.status().ToString().c_str());
      return;
    }
    lookups = r->trace.affinity_lookups;
    last = std::move(*r);
  }
  state.counters["lookups"] = static_cast<double>(lookups);
  state.counters["lookups_per_n2"] =
      static_cast<double>(lookups) / (double(p.size()) * p.size());
  state.counters["exemplars"] = last.exemplars.total();
  state.counters["outer_steps"] =
      static_cast<double>(last.trace.outer_steps.size());
  state.counters["oscillations"] = last.trace.oscillations;
  int max_inner = 0;
  for (const auto& s : last.trace.outer_steps) {
    for (const auto& c : s.categories)
      max_inner = std::max(max_inner, c.inner_steps);
  }
  state.counters["max_inner_steps"] = max_inner;
}
BENCHMARK(BM_McabeCore)
    ->Arg(300)
    ->Arg(1000)
    ->Arg(3000)
    ->Unit(benchmark::kMillisecond);

void BM_MiniBatchPeakMemory(benchmark::State& state) {
  const testing::PointSet p = Data(3000);
  FunctionAffinityOptions source_options;
  source_options.cache = false;  // the per-batch caches are the only memory
  auto source = FunctionAffinityProvider::Create(
      p.size(), [&p](int a, int b) { return testing::Rbf(p, a, b, kSigma); },
      source_options);
  const CategoryMembers elements = testing::Members(p);
  MiniBatchOptions options;
  options.batch_size = static_cast<int>(state.range(0));
  MiniBatchResult last;
  for (auto _ : state) {
    auto r = RunMcabeOffline(**source, elements, options);
    if (!r.ok()) {
      state.SkipWithError(r.status().ToString().c_str());
      return;
    }
    last = std::move(*r);
  }
  const MiniBatchTrace& t = last.trace;
  state.counters["peak_cached_pairs"] =
      static_cast<double>(t.peak_cached_pairs);
  state.counters["one_batch_pairs"] = static_cast<double>(t.max_batch_pairs);
  state.counters["table_MB"] = static_cast<double>(t.largest_table_bytes) / 1e6;
  state.counters["epochs"] = static_cast<double>(t.epochs.size());
  state.counters["batches_epoch1"] = t.epochs.front().num_batches;
  state.counters["psi_evaluations"] =
      static_cast<double>(t.affinity_evaluations);
  state.counters["exemplars"] = last.exemplars.total();
  state.counters["single_batch"] = t.reached_single_batch ? 1 : 0;
}
BENCHMARK(BM_MiniBatchPeakMemory)
    ->Arg(250)
    ->Arg(500)
    ->Arg(1000)
    ->Arg(3000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Runs Affinity Propagation on `elements` of `psi` with range(1) threads (0 =
// no pool, the calling thread alone) and reports its exemplars, whether
// every category converged, and the most iterations a category took.
void RunAffinityPropagationBenchmark(benchmark::State& state, AffinityProvider& psi,
                                     const CategoryMembers& elements) {
  const int threads = static_cast<int>(state.range(1));
  std::unique_ptr<ThreadPool> pool;
  if (threads > 0) pool = std::make_unique<ThreadPool>(ThreadPoolOptions{.num_threads = threads});
  AffinityPropagationResult last;
  for (auto _ : state) {
    auto r = RunAffinityPropagation(psi, elements, {}, pool.get());
    if (!r.ok()) {
      state.SkipWithError(r.status().ToString().c_str());
      return;
    }
    last = std::move(*r);
  }
  int iterations = 0;
  for (const auto& c : last.categories) iterations = std::max(iterations, c.iterations);
  state.counters["exemplars"] = last.exemplars.total();
  state.counters["all_converged"] = last.all_converged ? 1 : 0;
  state.counters["max_iterations"] = iterations;
}

void BM_AffinityPropagation(benchmark::State& state) {
  const testing::PointSet p = Data(static_cast<int>(state.range(0)));
  auto psi = testing::DenseRbf(p, kSigma);
  RunAffinityPropagationBenchmark(state, *psi, testing::Members(p));
}
BENCHMARK(BM_AffinityPropagation)
    ->Args({300, 0})
    ->Args({1000, 0})
    ->Args({3000, 0})
    ->Unit(benchmark::kMillisecond);

// Vision-sized: 4000 elements per category (24000 in all), ψ = −distance
// computed on demand as for vision parts. The n×n message matrices (128 MB
// each) fit in no cache, as with a vision category of a dr-like fold.
void BM_AffinityPropagationVisionSized(benchmark::State& state) {
  const testing::PointSet p = Data(static_cast<int>(state.range(0)));
  auto psi = testing::NegativeEuclidean(p);
  RunAffinityPropagationBenchmark(state, *psi, testing::Members(p));
}
BENCHMARK(BM_AffinityPropagationVisionSized)
    ->Args({24000, 0})
    ->Args({24000, 2})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace roomcat::learning

BENCHMARK_MAIN();
