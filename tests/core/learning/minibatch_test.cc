#include "core/learning/minibatch.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "core/common/thread_pool.h"
#include "tests/core/learning/learning_test_data.h"

namespace roomcat::learning {
namespace {

using testing::MakePoints;
using testing::Members;
using testing::PointSet;
using testing::RingBlobs;

constexpr double kSigma = 1.0;

std::unique_ptr<FunctionAffinityProvider> UncachedRbf(const PointSet& p) {
  FunctionAffinityOptions options;
  options.cache = false;
  return std::move(
      FunctionAffinityProvider::Create(
          p.size(),
          [&p](int a, int b) { return testing::Rbf(p, a, b, kSigma); }, options)
          .value());
}

TEST(MiniBatchTest, OneBatchEqualsMcabeCore) {
  const PointSet p = MakePoints(RingBlobs(4, 40, 2.0), 17);
  auto psi = testing::DenseRbf(p, kSigma);
  MiniBatchOptions options;
  options.batch_size = p.size();
  options.mcabe.seed = 5;
  auto wrapped = RunMcabeOffline(*psi, Members(p), options);
  auto core = RunMcabeCore(*psi, Members(p), options.mcabe);
  ASSERT_TRUE(wrapped.ok() && core.ok()) << wrapped.status().ToString();
  EXPECT_EQ(wrapped->exemplars.members, core->exemplars.members);
  ASSERT_EQ(wrapped->trace.epochs.size(), 1u);
  EXPECT_EQ(wrapped->trace.epochs[0].num_batches, 1);
  EXPECT_TRUE(wrapped->trace.reached_single_batch);
}

TEST(MiniBatchTest,
     OfflineEpochsEndInASingleBatchAndNeverHoldMoreThanOneBatch) {
  const PointSet p = MakePoints(RingBlobs(3, 200, 2.0), 23);
  auto psi = UncachedRbf(p);
  MiniBatchOptions options;
  options.batch_size = 150;
  auto r = RunMcabeOffline(*psi, Members(p), options);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const MiniBatchTrace& t = r->trace;
  ASSERT_GE(t.epochs.size(), 2u);
  EXPECT_GT(t.epochs[0].num_batches, 1);
  EXPECT_EQ(t.epochs.back().num_batches, 1);
  EXPECT_TRUE(t.reached_single_batch);
  for (size_t e = 0; e < t.epochs.size(); ++e) {
    EXPECT_LE(t.epochs[e].largest_batch, options.batch_size) << "epoch " << e;
    if (e > 0) {
      EXPECT_EQ(t.epochs[e].input_elements, t.epochs[e - 1].output_exemplars);
    }
  }
  EXPECT_LE(t.max_batch_pairs, 150 * 149 / 2);
  EXPECT_GT(t.peak_cached_pairs, 0);
  EXPECT_LE(t.peak_cached_pairs, t.max_batch_pairs);
  // Pairs across first-epoch batches are never computed.
  const int64_t n = p.size();
  EXPECT_LT(t.affinity_evaluations, n * (n - 1) / 2);
  for (int c = 0; c < 3; ++c) EXPECT_GE(r->exemplars.members[c].size(), 1u);
  EXPECT_EQ(r->exemplars.total(), t.epochs.back().output_exemplars);
}

TEST(MiniBatchTest, FirstEpochUsesTheRequestedNumberOfBatches) {
  const PointSet p = MakePoints(RingBlobs(3, 60, 2.0), 14);
  auto psi = testing::DenseRbf(p, kSigma);
  MiniBatchOptions options;
  options.batch_size = p.size();  // memory alone would allow one batch
  options.first_epoch_batches = 4;
  auto r = RunMcabeOffline(*psi, Members(p), options);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_GE(r->trace.epochs.size(), 2u);
  EXPECT_EQ(r->trace.epochs[0].num_batches, 4);
  EXPECT_EQ(r->trace.epochs[0].largest_batch, 45);  // 15 of each category
  EXPECT_EQ(r->trace.epochs.back().num_batches, 1);
}

TEST(MiniBatchTest, APoolGivesTheSameDictionaryAsOneThread) {
  const PointSet p = MakePoints(RingBlobs(3, 100, 2.0), 27);
  auto psi = UncachedRbf(p);
  MiniBatchOptions options;
  options.batch_size = 120;
  ThreadPool pool(ThreadPoolOptions{2, 256});
  auto serial = RunMcabeOffline(*psi, Members(p), options);
  auto parallel = RunMcabeOffline(*psi, Members(p), options, &pool);
  ASSERT_TRUE(serial.ok() && parallel.ok());
  EXPECT_EQ(serial->exemplars.members, parallel->exemplars.members);
  EXPECT_EQ(serial->trace.peak_cached_pairs, parallel->trace.peak_cached_pairs);
}

TEST(MiniBatchTest, SameSeedsGiveTheSameDictionary) {
  const PointSet p = MakePoints(RingBlobs(3, 80, 2.0), 4);
  auto psi = testing::DenseRbf(p, kSigma);
  MiniBatchOptions options;
  options.batch_size = 90;
  options.seed = 12;
  auto a = RunMcabeOffline(*psi, Members(p), options);
  auto b = RunMcabeOffline(*psi, Members(p), options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->exemplars.members, b->exemplars.members);
}

TEST(MiniBatchTest, RejectsABatchSizeBelowTheNumberOfCategories) {
  const PointSet p = MakePoints(RingBlobs(4, 10, 2.0), 4);
  auto psi = testing::DenseRbf(p, kSigma);
  MiniBatchOptions options;
  options.batch_size = 3;
  auto r = RunMcabeOffline(*psi, Members(p), options);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("minibatch.batch_size"),
            std::string::npos);
}

TEST(MiniBatchTest, HandlesACategoryWithFewerElementsThanBatches) {
  PointSet p =
      MakePoints({{0, 0, 1, 120, 0}, {4, 0, 1, 2, 1}, {0, 4, 1, 120, 2}}, 8);
  auto psi = testing::DenseRbf(p, kSigma);
  MiniBatchOptions options;
  options.batch_size = 40;
  auto r = RunMcabeOffline(*psi, Members(p), options);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GE(r->exemplars.members[1].size(), 1u);
  EXPECT_TRUE(r->trace.reached_single_batch);
}

// Online mode (§5.2): batches of a few samples per category arrive one by one.
CategoryMembers Slice(const PointSet& p, int begin, int end) {
  CategoryMembers m;
  m.members.resize(p.num_categories);
  for (int i = begin; i < end; ++i) m.members[p.category[i]].push_back(i);
  return m;
}

PointSet Interleaved(int k, int per_category, uint64_t seed) {
  // Categories interleaved so every slice holds all of them.
  const PointSet blocked = MakePoints(RingBlobs(k, per_category, 2.0), seed);
  PointSet p;
  p.num_categories = k;
  for (int i = 0; i < per_category; ++i) {
    for (int c = 0; c < k; ++c) {
      const int src = c * per_category + i;
      p.x.push_back(blocked.x[src]);
      p.y.push_back(blocked.y[src]);
      p.category.push_back(c);
    }
  }
  return p;
}

TEST(OnlineMcabeTest, TheDictionaryNeverExceedsItsSizeLimit) {
  const PointSet p = Interleaved(3, 120, 19);
  auto psi = UncachedRbf(p);
  OnlineMcabeOptions options;
  options.max_dictionary_size = 40;
  options.batching.batch_size = 100;
  auto online = OnlineMcabe::Create(*psi, 3, options);
  ASSERT_TRUE(online.ok()) << online.status().ToString();
  int compressions = 0;
  for (int begin = 0; begin < p.size(); begin += 60) {
    ASSERT_TRUE(online->AddBatch(Slice(p, begin, begin + 60)).ok());
    const CategoryMembers& dict = online->dictionary();
    EXPECT_LE(dict.total(), options.max_dictionary_size)
        << "after batch at " << begin;
    for (const auto& m : dict.members) EXPECT_GE(m.size(), 1u);
    compressions += online->history().back().compression_epochs;
    EXPECT_LE(online->history().back().peak_cached_pairs, 100 * 99 / 2);
  }
  EXPECT_GT(compressions, 0)
      << "the limit was meant to be exceeded and enforced";
  EXPECT_EQ(online->history().size(), 6u);
}

TEST(OnlineMcabeTest, RejectsARepeatedElementAndKeepsTheDictionary) {
  const PointSet p = Interleaved(2, 40, 3);
  auto psi = UncachedRbf(p);
  auto online = OnlineMcabe::Create(*psi, 2, {});
  ASSERT_TRUE(online.ok());
  ASSERT_TRUE(online->AddBatch(Slice(p, 0, 40)).ok());
  const CategoryMembers before = online->dictionary();
  CategoryMembers again = Slice(p, 40, 60);
  again.members[0].push_back(
      before.members[0][0]);  // an id the dictionary holds
  const Status s = online->AddBatch(again);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("already in the dictionary"), std::string::npos)
      << s.ToString();
  EXPECT_EQ(online->dictionary().members, before.members);
}

TEST(OnlineMcabeTest, ReportsADictionaryThatCannotBeCompressed) {
  // Every affinity equal: MCABE keeps every element, so no epoch can shrink it.
  const int n = 30;
  auto psi =
      DenseAffinityProvider::FromFunction(n, [](int, int) { return 1.0; });
  ASSERT_TRUE(psi.ok());
  OnlineMcabeOptions options;
  options.max_dictionary_size = 10;
  auto online = OnlineMcabe::Create(**psi, 2, options);
  ASSERT_TRUE(online.ok());
  CategoryMembers batch;
  batch.members.resize(2);
  for (int i = 0; i < n; ++i) batch.members[i % 2].push_back(i);
  const Status s = online->AddBatch(batch);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << s.ToString();
  EXPECT_EQ(online->dictionary().total(), 0);
}

TEST(OnlineMcabeTest, RejectsALimitBelowTheNumberOfCategories) {
  const PointSet p = Interleaved(3, 5, 3);
  auto psi = UncachedRbf(p);
  OnlineMcabeOptions options;
  options.max_dictionary_size = 2;
  EXPECT_FALSE(OnlineMcabe::Create(*psi, 3, options).ok());
}

TEST(OnlineMcabeTest, ASeededDictionaryIsKeptAndGrownByTheNextBatch) {
  const PointSet p = Interleaved(3, 60, 5);
  auto psi = UncachedRbf(p);
  // The "current dictionary": MCABE-core's exemplars of the first 60 points.
  auto first = OnlineMcabe::Create(*psi, 3, {});
  ASSERT_TRUE(first.ok());
  ASSERT_TRUE(first->AddBatch(Slice(p, 0, 60)).ok());
  const CategoryMembers current = first->dictionary();

  auto online = OnlineMcabe::Create(*psi, 3, {});
  ASSERT_TRUE(online.ok());
  ASSERT_TRUE(online->Seed(current).ok());
  EXPECT_EQ(online->dictionary().members, current.members);
  ASSERT_TRUE(online->AddBatch(Slice(p, 60, 120)).ok());
  // Under the size limit: the seed stays and the batch's exemplars join it.
  for (int c = 0; c < 3; ++c) {
    const auto& now = online->dictionary().members[c];
    for (ElementId id : current.members[c]) {
      EXPECT_TRUE(std::binary_search(now.begin(), now.end(), id)) << "seed id " << id;
    }
    EXPECT_GT(now.size(), current.members[c].size());
  }
  EXPECT_EQ(online->history().back().stacked, online->dictionary().total());
}

TEST(OnlineMcabeTest, SeedRefusesBadIdsAndALateCall) {
  const PointSet p = Interleaved(2, 20, 3);
  auto psi = UncachedRbf(p);
  auto online = OnlineMcabe::Create(*psi, 2, {});
  ASSERT_TRUE(online.ok());
  CategoryMembers outside;
  outside.members = {{0}, {static_cast<ElementId>(p.size())}};
  Status s = online->Seed(outside);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("outside"), std::string::npos) << s.ToString();
  CategoryMembers twice;
  twice.members = {{0}, {0}};
  s = online->Seed(twice);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("twice"), std::string::npos) << s.ToString();
  CategoryMembers three;
  three.members = {{0}, {1}, {2}};
  EXPECT_EQ(online->Seed(three).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(online->dictionary().total(), 0) << "a refused seed changes nothing";
  ASSERT_TRUE(online->AddBatch(Slice(p, 0, 20)).ok());
  CategoryMembers fine;
  fine.members = {{20}, {21}};
  EXPECT_EQ(online->Seed(fine).code(), StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace roomcat::learning
