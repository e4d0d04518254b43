#include "core/eval/psi_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <fstream>

#include "tests/testing/temp_dir.h"

namespace roomcat::eval {
namespace {

// A ψ that depends only on the two hashes (so equal across runs) and counts
// calls.
struct FakePsi {
  std::vector<uint64_t> hashes;
  std::atomic<int> calls{0};
  double Value(int i, int j) const {
    const PairKey k = MakePairKey(hashes[i], hashes[j]);
    return static_cast<double>((k.lo * 31 + k.hi) % 1000) / 1000.0;
  }
  PsiFn Fn() {
    return [this](int i, int j) -> Result<double> {
      ++calls;
      return Value(i, j);
    };
  }
};

constexpr uint64_t kFp = 42;

TEST(PsiCacheTest, ComputesEveryPairOnceAndReadsThemBackNextTime) {
  testing::TempDir dir;
  const auto path = dir.path() / "psi.bin";
  FakePsi psi;
  psi.hashes = {11, 22, 33, 44, 55};
  ThreadPool pool({.num_threads = 1});
  PsiMatrixReport rep;
  auto m = PsiMatrix(psi.hashes, psi.Fn(), path, kFp, {.flush_every = 2}, &pool,
                     nullptr, &rep);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(rep.pairs, 15);  // 5·6/2 with the diagonal
  EXPECT_EQ(rep.computed, 15);
  EXPECT_EQ(psi.calls.load(), 15);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j)
      EXPECT_DOUBLE_EQ((*m)[i * 5 + j], psi.Value(i, j));
  }
  // Second run, graphs in another order plus a new one: only the new pairs are
  // computed.
  FakePsi again;
  again.hashes = {55, 33, 11, 22, 44, 66};
  auto m2 = PsiMatrix(again.hashes, again.Fn(), path, kFp, {}, nullptr, nullptr,
                      &rep);
  ASSERT_TRUE(m2.ok());
  EXPECT_EQ(rep.from_file, 15);
  EXPECT_EQ(again.calls.load(), 6);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j)
      EXPECT_DOUBLE_EQ((*m2)[i * 6 + j], again.Value(i, j));
  }
}

TEST(PsiCacheTest, SurvivesATruncatedFileAndRecomputesOnlyTheLostTail) {
  testing::TempDir dir;
  const auto path = dir.path() / "psi.bin";
  FakePsi psi;
  psi.hashes = {1, 2, 3, 4, 5, 6};
  ASSERT_TRUE(
      PsiMatrix(psi.hashes, psi.Fn(), path, kFp, {.flush_every = 1}, nullptr)
          .ok());
  const auto full = std::filesystem::file_size(path);
  ASSERT_EQ(full, 16u + 21u * 28u);
  // Cut mid-record: 7 whole records and half of the 8th survive.
  std::filesystem::resize_file(path, 16 + 7 * 28 + 13);
  PsiCacheLoadReport load;
  auto records = LoadPsiCache(path, kFp, &load);
  ASSERT_TRUE(records.ok());
  EXPECT_EQ(load.records, 7);
  EXPECT_EQ(load.dropped_bytes, 13);
  EXPECT_EQ(std::filesystem::file_size(path),
            16u + 7u * 28u);  // torn tail cut off

  FakePsi again;
  again.hashes = psi.hashes;
  PsiMatrixReport rep;
  auto m = PsiMatrix(again.hashes, again.Fn(), path, kFp, {}, nullptr, nullptr,
                     &rep);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(rep.from_file, 7);
  EXPECT_EQ(again.calls.load(), 21 - 7);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j)
      EXPECT_DOUBLE_EQ((*m)[i * 6 + j], again.Value(i, j));
  }
  EXPECT_EQ(std::filesystem::file_size(path), full);
}

TEST(PsiCacheTest, ACorruptRecordIsNeverTrusted) {
  testing::TempDir dir;
  const auto path = dir.path() / "psi.bin";
  FakePsi psi;
  psi.hashes = {7, 8, 9};
  ASSERT_TRUE(PsiMatrix(psi.hashes, psi.Fn(), path, kFp, {}, nullptr).ok());
  {
    // Flip a bit in the ψ of the third record.
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(16 + 2 * 28 + 17);
    f.put(static_cast<char>(0x5a));
  }
  FakePsi again;
  again.hashes = psi.hashes;
  PsiMatrixReport rep;
  auto m = PsiMatrix(again.hashes, again.Fn(), path, kFp, {}, nullptr, nullptr,
                     &rep);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(rep.load.records, 2);
  EXPECT_EQ(again.calls.load(), 4);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      EXPECT_DOUBLE_EQ((*m)[i * 3 + j], again.Value(i, j));
  }
}

TEST(PsiCacheTest, RefusesAFileOfOtherMatchingOptions) {
  testing::TempDir dir;
  const auto path = dir.path() / "psi.bin";
  FakePsi psi;
  psi.hashes = {1, 2};
  ASSERT_TRUE(PsiMatrix(psi.hashes, psi.Fn(), path, kFp, {}, nullptr).ok());
  auto m = PsiMatrix(psi.hashes, psi.Fn(), path, kFp + 1, {}, nullptr);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(PsiCacheFileName(kFp), PsiCacheFileName(kFp + 1));
}

TEST(PsiCacheTest, ReportsAFailingPsiNamingThePair) {
  testing::TempDir dir;
  auto m = PsiMatrix(
      {1, 2}, [](int, int) -> Result<double> { return InternalError("boom"); },
      dir.path() / "psi.bin", kFp, {}, nullptr);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().ToString().find("boom"), std::string::npos);
}

}  // namespace
}  // namespace roomcat::eval
