#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/common/thread_pool.h"
#include "core/learning/affinity_propagation.h"
#include "core/learning/greedy.h"
#include "tests/core/learning/learning_test_data.h"

namespace roomcat::learning {
namespace {

using testing::Blob;
using testing::MakePoints;
using testing::Members;
using testing::PointSet;

TEST(GreedyDictionaryTest, KeepsEveryElement) {
  const PointSet p = MakePoints(testing::RingBlobs(3, 7, 2.0), 1);
  auto d = GreedyDictionary(Members(p), p.size());
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->total(), p.size());
  EXPECT_EQ(d->members, Members(p).members);
  CategoryMembers empty{{{0}, {}}, {}};
  EXPECT_FALSE(GreedyDictionary(empty, 1).ok());
}

TEST(AffinityPropagationTest, FindsOneExemplarPerWellSeparatedSubCluster) {
  // Category 0 is three distant tight clumps; category 1 one clump.
  const std::vector<Blob> blobs{{0, 0, 0.3, 20, 0},
                                {10, 0, 0.3, 20, 0},
                                {0, 10, 0.3, 20, 0},
                                {30, 30, 0.3, 20, 1}};
  const PointSet p = MakePoints(blobs, 2);
  auto psi = DenseAffinityProvider::FromFunction(p.size(), [&](int a, int b) {
    return -((p.x[a] - p.x[b]) * (p.x[a] - p.x[b]) +
             (p.y[a] - p.y[b]) * (p.y[a] - p.y[b]));
  });
  ASSERT_TRUE(psi.ok());
  AffinityPropagationOptions options;
  options.preference_quantile = 0.0;  // fewest exemplars: one per clump
  auto r = RunAffinityPropagation(**psi, Members(p), options);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE(r->all_converged);
  EXPECT_EQ(r->exemplars.members[0].size(), 3u);
  std::vector<int> clump_hits(3, 0);
  for (ElementId e : r->exemplars.members[0]) ++clump_hits[e / 20];
  EXPECT_EQ(clump_hits, (std::vector<int>{1, 1, 1}));
  EXPECT_EQ(r->exemplars.members[1].size(), 1u);
}

TEST(AffinityPropagationTest, UsesTheMedianOffDiagonalSimilarityAsPreference) {
  // Off-diagonal similarities of category 0: {-1, -4, -9} each twice → median
  // -4.
  std::vector<double> m{0, -1, -4, -1, 0, -9, -4, -9, 0};
  auto psi = DenseAffinityProvider::Create(3, m);
  ASSERT_TRUE(psi.ok());
  CategoryMembers members{{{0, 1, 2}}, {}};
  AffinityPropagationOptions options;
  options.tie_noise = 0;
  auto r = RunAffinityPropagation(**psi, members, options);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->categories[0].preference, -4.0);
}

TEST(AffinityPropagationTest, ReportsNonConvergenceInsteadOfHidingIt) {
  const PointSet p = MakePoints(testing::RingBlobs(2, 40, 1.0), 6);
  auto psi = testing::DenseRbf(p, 1.0);
  AffinityPropagationOptions options;
  options.max_iterations = 3;
  auto r = RunAffinityPropagation(*psi, Members(p), options);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->all_converged);
  for (const auto& c : r->categories) {
    EXPECT_FALSE(c.converged);
    EXPECT_EQ(c.iterations, 3);
  }
  for (const auto& m : r->exemplars.members) EXPECT_GE(m.size(), 1u);
}

TEST(AffinityPropagationTest, HandlesOneElementAndIdenticalElements) {
  const int n = 11;
  std::vector<CategoryId> cats(n, 0);
  cats[10] = 1;  // category 1 has one element
  auto psi = DenseAffinityProvider::FromFunction(n, [&](int a, int b) {
    return cats[a] == cats[b] ? 1.0
                              : 0.0;  // category 0: ten identical elements
  });
  ASSERT_TRUE(psi.ok());
  auto r = RunAffinityPropagation(**psi, *GroupByCategory(cats, 2));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GE(r->exemplars.members[0].size(), 1u);
  EXPECT_EQ(r->exemplars.members[1], std::vector<ElementId>{10});
}

TEST(AffinityPropagationTest, GivesTheSameExemplarsWithAndWithoutThreads) {
  // 3 × 300 elements: several 64-row blocks per category, so the passes
  // really are split between threads.
  const PointSet p = MakePoints(testing::RingBlobs(3, 300, 2.0), 5);
  auto psi = testing::NegativeEuclidean(p);
  auto serial = RunAffinityPropagation(*psi, Members(p));
  ASSERT_TRUE(serial.ok()) << serial.status().ToString();
  ThreadPool pool({.num_threads = 3});
  auto threaded = RunAffinityPropagation(*psi, Members(p), {}, &pool);
  ASSERT_TRUE(threaded.ok()) << threaded.status().ToString();
  EXPECT_EQ(threaded->exemplars.members, serial->exemplars.members);
  for (size_t c = 0; c < serial->categories.size(); ++c) {
    EXPECT_EQ(threaded->categories[c].iterations, serial->categories[c].iterations) << c;
    EXPECT_GT(serial->categories[c].exemplars, 1) << c;
    EXPECT_LT(serial->categories[c].exemplars, 300) << c;
  }
}

TEST(AffinityPropagationTest, RejectsDampingOutsideItsRange) {
  AffinityPropagationOptions options;
  options.damping = 0.95;
  EXPECT_NE(options.Validate().message().find("affinity_propagation.damping"),
            std::string::npos);
}

TEST(AffinityPropagationTest, ANanAffinityIsAnErrorNamingThePair) {
  auto psi = FunctionAffinityProvider::Create(4, [](int a, int b) {
    return a + b == 5 ? std::nan("") : -1.0 * std::abs(a - b);
  });
  ASSERT_TRUE(psi.ok());
  CategoryMembers members{{{0, 1}, {2, 3}}, {}};
  auto r = RunAffinityPropagation(**psi, members);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("ψ(2, 3)"), std::string::npos)
      << r.status().ToString();
}

}  // namespace
}  // namespace roomcat::learning
