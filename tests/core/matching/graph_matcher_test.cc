#include "core/matching/graph_matcher.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <set>

#include "tests/testing/lmvg_fixtures.h"

namespace roomcat::matching {
namespace {

using lmvg::Graph;
using lmvg::Node;
using ::testing::HasSubstr;

std::unique_ptr<GraphMatcher> Reference(const MatchingOptions& o = {}) {
  auto m = MakeReferenceMatcher(o);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return std::move(m).value();
}

std::unique_ptr<GraphMatcher> Fast(const MatchingOptions& o = {}) {
  auto m = MakeFastMatcher(o);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return std::move(m).value();
}

MatchResult MatchOrDie(const GraphMatcher& m, const Graph& a, const Graph& b) {
  Result<MatchResult> r = m.Match(a, b);
  EXPECT_TRUE(r.ok()) << m.name() << ": " << r.status().ToString();
  return r.ok() ? *r : MatchResult{};
}

Node At(double x, double y, double eta,
        Eigen::Vector2d normal = Eigen::Vector2d::UnitX()) {
  Node n;
  n.position = {x, y};
  n.eta = eta;
  n.normal = normal;
  return n;
}

class BothSolversTest : public ::testing::TestWithParam<bool> {
 protected:
  std::unique_ptr<GraphMatcher> Matcher(const MatchingOptions& o = {}) {
    return GetParam() ? Fast(o) : Reference(o);
  }
};

INSTANTIATE_TEST_SUITE_P(Solvers, BothSolversTest,
                         ::testing::Values(false, true), [](const auto& info) {
                           return info.param ? "Fast" : "Reference";
                         });

TEST_P(BothSolversTest, IdenticalGraphsGivePsiOne) {
  auto m = Matcher();
  for (const Graph& g :
       {testing::RandomGraph(12, 7), testing::RoomGraph(16, 4.0, 3.0, 2),
        testing::RandomGraph(2, 3)}) {
    const MatchResult r = MatchOrDie(*m, g, g);
    EXPECT_DOUBLE_EQ(r.psi, 1.0) << "n=" << g.size();
    EXPECT_EQ(static_cast<int>(r.assignment.size()), g.size());
  }
}

TEST_P(BothSolversTest, PermutationLeavesPsiUnchangedAndIsRecovered) {
  auto m = Matcher();
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Graph g = testing::RandomGraph(14, seed);
    const Graph other =
        testing::NoisyCopy(g, {0.1, 0.1, 0.1, 0.05}, seed + 100);
    const std::vector<int> perm = testing::RandomPermutation(14, seed);
    const MatchResult self = MatchOrDie(*m, g, testing::PermuteGraph(g, perm));
    EXPECT_DOUBLE_EQ(self.psi, 1.0);
    ASSERT_EQ(self.assignment.size(), 14u);
    for (const auto& [i, j] : self.assignment)
      EXPECT_EQ(j, perm[i]) << "node " << i;
    // Permuting one side of a non-trivial pair does not change ψ either.
    const double psi = MatchOrDie(*m, g, other).psi;
    EXPECT_NEAR(MatchOrDie(*m, g, testing::PermuteGraph(other, perm)).psi, psi,
                1e-9);
  }
}

TEST_P(BothSolversTest, PsiIsSymmetric) {
  auto m = Matcher();
  for (std::uint64_t seed = 20; seed < 26; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Graph a = testing::RandomGraph(9, seed);
    const Graph b =
        testing::RandomGraph(9 + static_cast<int>(seed % 3), seed + 50);
    const MatchResult ab = MatchOrDie(*m, a, b);
    const MatchResult ba = MatchOrDie(*m, b, a);
    EXPECT_EQ(ab.psi, ba.psi);
    // The assignment is reported in each call's argument order.
    std::set<std::pair<int, int>> flipped;
    for (const auto& [i, j] : ba.assignment) flipped.insert({j, i});
    const std::set<std::pair<int, int>> forward(ab.assignment.begin(),
                                                ab.assignment.end());
    EXPECT_EQ(forward, flipped);
  }
}

TEST_P(BothSolversTest, DifferentVisibilityKillsTheEdgeTerm) {
  auto m = Matcher();
  Graph seen({At(0, 0, 0.1), At(2, 0, -0.3, -Eigen::Vector2d::UnitX())});
  seen.SetVisible(0, 1, true);
  Graph hidden({At(0, 0, 0.1), At(2, 0, -0.3, -Eigen::Vector2d::UnitX())});
  EXPECT_DOUBLE_EQ(MatchOrDie(*m, seen, seen).psi, 1.0);
  // Only the two f1 terms remain: (1 + 1) / (2 · 2).
  EXPECT_DOUBLE_EQ(MatchOrDie(*m, seen, hidden).psi, 0.5);
}

bool SomeNodeTwice(const std::vector<std::pair<int, int>>& assignment,
                   bool first) {
  std::set<int> seen;
  for (const auto& [i, j] : assignment) {
    if (!seen.insert(first ? i : j).second) return true;
  }
  return false;
}

TEST_P(BothSolversTest, RhoMergesTwoCloseNodesOfTheLargerGraphOnly) {
  auto m = Matcher();
  const Graph one({At(0, 0, 0.2)});
  const double f1_same = 1.0, f1_far = std::exp(-2.0), rho = std::exp(-0.5);
  {
    const Graph close({At(0, 0, 0.2), At(0.24, 0, 0.6)});
    const MatchResult r = MatchOrDie(*m, one, close);
    EXPECT_EQ(r.assignment, (std::vector<std::pair<int, int>>{{0, 0}, {0, 1}}));
    EXPECT_NEAR(r.score, f1_same + f1_far + 2 * rho, 1e-12);
    // Argument order does not matter: ρ still belongs to the larger graph.
    const MatchResult swapped = MatchOrDie(*m, close, one);
    EXPECT_EQ(swapped.assignment,
              (std::vector<std::pair<int, int>>{{0, 0}, {1, 0}}));
  }
  {
    const Graph apart(
        {At(0, 0, 0.2), At(0.26, 0, 0.6)});  // beyond merge_radius 0.25
    const MatchResult r = MatchOrDie(*m, one, apart);
    EXPECT_EQ(r.assignment, (std::vector<std::pair<int, int>>{{0, 0}}));
    EXPECT_NEAR(r.score, 1.0, 1e-12);
  }
  {
    // Same size: nobody takes two nodes even though both pairs are close.
    const Graph a({At(0, 0, 0.2), At(0.1, 0, 0.2)});
    const Graph b({At(5, 5, 0.2), At(5.1, 5, 0.2)});
    const MatchResult r = MatchOrDie(*m, a, b);
    EXPECT_FALSE(SomeNodeTwice(r.assignment, true));
    EXPECT_FALSE(SomeNodeTwice(r.assignment, false));
  }
  {
    // In a bigger problem a node of the larger graph never appears twice.
    const Graph small = testing::RandomGraph(6, 4, {.extent = 1.0});
    const Graph large = testing::RandomGraph(9, 5, {.extent = 1.0});
    const MatchResult r = MatchOrDie(*m, large, small);
    EXPECT_FALSE(SomeNodeTwice(r.assignment, true));
    EXPECT_TRUE(SomeNodeTwice(r.assignment, false))
        << "dense 1 m² graphs should trigger ρ";
  }
}

TEST(AffinityModelTest, RhoEntriesOnlyForTheLargerGraphWithinRadius) {
  const Graph one({At(0, 0, 0.2)});
  const Graph two({At(0, 0, 0.2), At(0.2, 0, 0.2)});
  const Graph two_far({At(0, 0, 0.2), At(0.3, 0, 0.2)});
  const MatchingOptions o;
  EXPECT_GT(AffinityModel(one, two, o).Entry(0, 0, 0, 1), 0.0);
  EXPECT_EQ(AffinityModel(one, two_far, o).Entry(0, 0, 0, 1), 0.0);
  EXPECT_GT(AffinityModel(two, one, o).Entry(0, 0, 1, 0), 0.0);
  EXPECT_EQ(AffinityModel(two, two, o).Entry(0, 0, 0, 1), 0.0);
  EXPECT_EQ(AffinityModel(two, two, o).Entry(0, 0, 1, 0), 0.0);
}

TEST_P(BothSolversTest, DegenerateGraphsGiveDefinedAnswers) {
  auto m = Matcher();
  const Graph empty;
  EXPECT_EQ(MatchOrDie(*m, empty, empty).psi, 0.0);
  EXPECT_EQ(MatchOrDie(*m, empty, testing::RandomGraph(3, 1)).psi, 0.0);
  EXPECT_TRUE(
      MatchOrDie(*m, testing::RandomGraph(3, 1), empty).assignment.empty());
  // One node each: ψ = f1.
  EXPECT_NEAR(
      MatchOrDie(*m, Graph({At(0, 0, 0.1)}), Graph({At(3, 3, 0.3)})).psi,
      std::exp(-0.5), 1e-15);
  // Coincident nodes (D = 0 edges) are identical edges, not 0/0.
  Graph stacked({At(1, 1, 0.0), At(1, 1, 0.5), At(1, 1, -0.5)});
  EXPECT_DOUBLE_EQ(MatchOrDie(*m, stacked, stacked).psi, 1.0);
  for (int n1 = 0; n1 <= 2; ++n1) {
    for (int n2 = 0; n2 <= 2; ++n2) {
      const double psi = MatchOrDie(*m, testing::RandomGraph(n1, 9),
                                    testing::RandomGraph(n2, 10))
                             .psi;
      EXPECT_TRUE(std::isfinite(psi)) << n1 << "x" << n2;
      EXPECT_GE(psi, 0.0);
      EXPECT_LE(psi, 1.0);
    }
  }
}

TEST_P(BothSolversTest, PsiFallsOnAverageAsNoiseGrows) {
  auto m = Matcher();
  const double levels[] = {0.0, 0.05, 0.15, 0.3, 0.6};
  double previous = 2.0;
  for (double level : levels) {
    double sum = 0;
    constexpr int kTrials = 6;
    for (int t = 0; t < kTrials; ++t) {
      const Graph g = testing::RandomGraph(10, 300 + t);
      const testing::GraphNoise noise{level, level, level, level / 2};
      sum += MatchOrDie(*m, g, testing::NoisyCopy(g, noise, 400 + t)).psi;
    }
    const double mean = sum / kTrials;
    EXPECT_LT(mean, previous) << "noise level " << level;
    previous = mean;
  }
}

// The central contract of the fast solver: without pruning it finds the
// same ψ as the dense reference.
TEST(FastMatcherTest, AgreesWithReferenceWithoutPruning) {
  MatchingOptions o;
  o.pruning.mode = PruningMode::kOff;
  auto ref = Reference(o);
  auto fast = Fast(o);
  int rho_cases = 0;
  for (std::uint64_t seed = 1; seed <= 24; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    testing::FixtureRng rng(seed);
    const int n1 = 2 + rng.UniformInt(12);
    const int n2 = n1 + rng.UniformInt(5);
    // Small extents make close node pairs, so ρ takes part.
    const testing::RandomGraphOptions go{.extent = seed % 2 ? 1.5 : 5.0};
    const Graph a = testing::RandomGraph(n1, seed * 2, go);
    const Graph b = seed % 3 == 0 ? testing::NoisyCopy(
                                        testing::RandomGraph(n2, seed * 2, go),
                                        {0.05, 0.1, 0.1, 0.05}, seed)
                                  : testing::RandomGraph(n2, seed * 2 + 1, go);
    const MatchResult r = MatchOrDie(*ref, a, b);
    const MatchResult f = MatchOrDie(*fast, a, b);
    EXPECT_NEAR(f.psi, r.psi, 1e-6) << n1 << " x " << n2;
    EXPECT_FALSE(f.pruned);
    if (SomeNodeTwice(r.assignment, true) || SomeNodeTwice(r.assignment, false))
      ++rho_cases;
  }
  EXPECT_GT(rho_cases, 0) << "the seeds should exercise ρ";
}

// The exact table stores each G2 block as rows of whole 8-float vectors
// starting at an aligned column; sizes around multiples of 8 and rows of
// several vectors exercise the padding, which the small pairs above do not.
TEST(FastMatcherTest, AgreesWithReferenceAcrossTableRowPadding) {
  MatchingOptions o;
  o.pruning.mode = PruningMode::kOff;
  auto ref = Reference(o);
  auto fast = Fast(o);
  const std::pair<int, int> sizes[] = {{8, 8}, {9, 16}, {16, 17}, {23, 25},
                                       {31, 33}, {40, 41}};
  std::uint64_t seed = 300;
  for (const auto& [n1, n2] : sizes) {
    ++seed;
    SCOPED_TRACE("seed " + std::to_string(seed) + ", " + std::to_string(n1) +
                 " x " + std::to_string(n2));
    const testing::RandomGraphOptions go{.extent = seed % 2 ? 2.0 : 5.0};
    const Graph a = testing::RandomGraph(n1, seed, go);
    const Graph b = testing::NoisyCopy(testing::RandomGraph(n2, seed, go),
                                       {0.05, 0.1, 0.1, 0.05}, seed + 1);
    const MatchResult r = MatchOrDie(*ref, a, b);
    const MatchResult f = MatchOrDie(*fast, a, b);
    EXPECT_NEAR(f.psi, r.psi, 1e-6);
    EXPECT_EQ(f.assignment, r.assignment);
  }
}

// The fast solver keeps its table buffer per thread for the next match
// (max_retained_table_bytes); stale contents from a larger or smaller
// earlier pair must never leak into the answer.
TEST(FastMatcherTest, ReusedTableBufferGivesTheAnswerOfAFreshOne) {
  MatchingOptions fresh_options;
  fresh_options.pruning.mode = PruningMode::kOff;
  fresh_options.max_retained_table_bytes = 0;
  MatchingOptions reuse_options = fresh_options;
  reuse_options.max_retained_table_bytes = 64 << 20;
  auto fresh = Fast(fresh_options);
  auto reuse = Fast(reuse_options);
  // Large, small, large again, then sizes in between: every buffer but the
  // first is a reused one holding another pair's values.
  for (int n : {30, 9, 30, 17, 26, 30}) {
    SCOPED_TRACE("seed " + std::to_string(400 + n) + ", n=" +
                 std::to_string(n));
    const Graph a = testing::RandomGraph(n, 400 + n);
    const Graph b = testing::NoisyCopy(testing::RandomGraph(n + 2, 500 + n),
                                       {0.05, 0.1, 0.1, 0.05}, 600 + n);
    const MatchResult f = MatchOrDie(*fresh, a, b);
    const MatchResult r = MatchOrDie(*reuse, a, b);
    EXPECT_EQ(r.psi, f.psi);
    EXPECT_EQ(r.assignment, f.assignment);
    EXPECT_EQ(r.power_iterations, f.power_iterations);
  }
}

// Two M·x kernels (several table rows per pass over x and y, or one row at
// a time), chosen by table size; they must give the same answer bit for bit.
TEST(FastMatcherTest, RowAndRowGroupKernelsGiveTheSameAnswer) {
  MatchingOptions grouped;
  grouped.pruning.mode = PruningMode::kOff;
  grouped.grouped_kernel_max_table_bytes = std::int64_t{1} << 40;
  MatchingOptions rows = grouped;
  rows.grouped_kernel_max_table_bytes = 0;
  auto g = Fast(grouped);
  auto r = Fast(rows);
  for (int n : {2, 5, 9, 16, 23, 34}) {
    SCOPED_TRACE("seed " + std::to_string(700 + n) + ", n=" +
                 std::to_string(n));
    const Graph a = testing::RandomGraph(n, 700 + n, {.extent = 2.0});
    const Graph b = testing::NoisyCopy(testing::RandomGraph(n + 3, 800 + n),
                                       {0.05, 0.1, 0.1, 0.05}, 900 + n);
    const MatchResult mg = MatchOrDie(*g, a, b);
    const MatchResult mr = MatchOrDie(*r, a, b);
    EXPECT_EQ(mg.psi, mr.psi);
    EXPECT_EQ(mg.assignment, mr.assignment);
    EXPECT_EQ(mg.power_iterations, mr.power_iterations);
  }
}

TEST(FastMatcherTest, RejectsNegativeBufferAndKernelLimits) {
  MatchingOptions o;
  o.max_retained_table_bytes = -1;
  EXPECT_THAT(MakeFastMatcher(o).status().message(),
              HasSubstr("max_retained_table_bytes"));
  o = MatchingOptions{};
  o.grouped_kernel_max_table_bytes = -1;
  EXPECT_THAT(MakeFastMatcher(o).status().message(),
              HasSubstr("grouped_kernel_max_table_bytes"));
}

TEST(FastMatcherTest, PruningKeepsIdenticalGraphsAtOneAndSaysSo) {
  MatchingOptions o;
  o.pruning.mode = PruningMode::kOn;
  o.pruning.candidates_per_node = 6;
  auto fast = Fast(o);
  const Graph g = testing::RandomGraph(40, 77);
  const MatchResult r = MatchOrDie(
      *fast, g, testing::PermuteGraph(g, testing::RandomPermutation(40, 1)));
  EXPECT_TRUE(r.pruned);
  EXPECT_LT(r.candidate_assignments, 40 * 40);
  EXPECT_DOUBLE_EQ(r.psi, 1.0);
  const MatchResult noisy =
      MatchOrDie(*fast, g, testing::NoisyCopy(g, {0.1, 0.1, 0.1, 0.1}, 3));
  EXPECT_GT(noisy.psi, 0.0);
  EXPECT_LE(noisy.psi, 1.0);
}

TEST(FastMatcherTest, AutoPruningStartsAboveTheTableLimit) {
  MatchingOptions o;
  o.pruning.max_exact_table_entries =
      100;  // 6 x 6 nodes: 15 packed triangles of 15 floats
  const Graph a = testing::RandomGraph(6, 1), b = testing::RandomGraph(6, 2);
  EXPECT_TRUE(MatchOrDie(*Fast(o), a, b).pruned);
  EXPECT_FALSE(MatchOrDie(*Fast(), a, b).pruned);
  o.pruning.mode = PruningMode::kOff;
  const Result<MatchResult> r = Fast(o)->Match(a, b);
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(r.status().message(), HasSubstr("max_exact_table_entries"));
}

TEST(ReferenceMatcherTest, RefusesMatricesAboveTheDenseLimit) {
  MatchingOptions o;
  o.max_dense_entries = 100;
  const Result<MatchResult> r = Reference(o)->Match(testing::RandomGraph(5, 1),
                                                    testing::RandomGraph(5, 2));
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  EXPECT_THAT(r.status().message(), HasSubstr("max_dense_entries"));
}

TEST(GraphMatcherTest, RejectsNonFiniteGraphsAndBadOptions) {
  Graph bad({At(0, 0, std::numeric_limits<double>::quiet_NaN())});
  const Result<MatchResult> r = Fast()->Match(testing::RandomGraph(3, 1), bad);
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("g2 node 0: eta"));
  MatchingOptions o;
  o.sigma_eta = 0;
  EXPECT_THAT(MakeFastMatcher(o).status().message(),
              HasSubstr("matching.sigma_eta"));
  o = {};
  o.pruning.candidates_per_node = 0;
  EXPECT_THAT(MakeReferenceMatcher(o).status().message(),
              HasSubstr("candidates_per_node"));
}

}  // namespace
}  // namespace roomcat::matching
