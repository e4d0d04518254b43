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
  // A raw score unrelated to ψ, so a mix-up of the two shows.
  double Score(int i, int j) const {
    const PairKey k = MakePairKey(hashes[i], hashes[j]);
    return 100.0 + static_cast<double>((k.lo * 7 + k.hi * 3) % 977);
  }
  PsiFn Fn() {
    return [this](int i, int j) -> Result<PsiValue> {
      ++calls;
      return PsiValue{Value(i, j), Score(i, j)};
    };
  }
  // Both matrices hold the pair values of these hashes.
  void ExpectMatrices(const PsiMatrices& m) const {
    const int n = static_cast<int>(hashes.size());
    ASSERT_EQ(m.psi.size(), static_cast<size_t>(n * n));
    ASSERT_EQ(m.score.size(), static_cast<size_t>(n * n));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        EXPECT_DOUBLE_EQ(m.psi[i * n + j], Value(i, j)) << i << "," << j;
        EXPECT_DOUBLE_EQ(m.score[i * n + j], Score(i, j)) << i << "," << j;
      }
    }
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
  psi.ExpectMatrices(*m);
  // Second run, graphs in another order plus a new one: only the new pairs are
  // computed.
  FakePsi again;
  again.hashes = {55, 33, 11, 22, 44, 66};
  auto m2 = PsiMatrix(again.hashes, again.Fn(), path, kFp, {}, nullptr, nullptr,
                      &rep);
  ASSERT_TRUE(m2.ok());
  EXPECT_EQ(rep.from_file, 15);
  EXPECT_EQ(again.calls.load(), 6);
  again.ExpectMatrices(*m2);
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
  ASSERT_EQ(full, 16u + 21u * 36u);
  // Cut mid-record: 7 whole records and half of the 8th survive.
  std::filesystem::resize_file(path, 16 + 7 * 36 + 13);
  PsiCacheLoadReport load;
  auto records = LoadPsiCache(path, kFp, &load);
  ASSERT_TRUE(records.ok());
  EXPECT_EQ(load.records, 7);
  EXPECT_EQ(load.dropped_bytes, 13);
  EXPECT_EQ(std::filesystem::file_size(path),
            16u + 7u * 36u);  // torn tail cut off

  FakePsi again;
  again.hashes = psi.hashes;
  PsiMatrixReport rep;
  auto m = PsiMatrix(again.hashes, again.Fn(), path, kFp, {}, nullptr, nullptr,
                     &rep);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(rep.from_file, 7);
  EXPECT_EQ(again.calls.load(), 21 - 7);
  again.ExpectMatrices(*m);
  EXPECT_EQ(std::filesystem::file_size(path), full);
}

TEST(PsiCacheTest, ACorruptRecordIsNeverTrusted) {
  testing::TempDir dir;
  const auto path = dir.path() / "psi.bin";
  FakePsi psi;
  psi.hashes = {7, 8, 9};
  ASSERT_TRUE(PsiMatrix(psi.hashes, psi.Fn(), path, kFp, {}, nullptr).ok());
  {
    // Overwrite a byte of the ψ of the third record.
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(16 + 2 * 36 + 17);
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
  again.ExpectMatrices(*m);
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
      {1, 2},
      [](int, int) -> Result<PsiValue> { return InternalError("boom"); },
      dir.path() / "psi.bin", kFp, {}, nullptr);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().ToString().find("boom"), std::string::npos);
}

TEST(PsiCacheTest, AVersionOneFileIsRecomputedWithScores) {
  testing::TempDir dir;
  const auto path = dir.path() / "psi.bin";
  {
    // A version-1 file: header "RCPSI\0\0\1" + fingerprint, then one
    // 28-byte record (no score). Its values must not be trusted now.
    std::ofstream f(path, std::ios::binary);
    const char magic[8] = {'R', 'C', 'P', 'S', 'I', 0, 0, 1};
    f.write(magic, 8);
    for (int i = 0; i < 8; ++i)
      f.put(static_cast<char>((kFp >> (8 * i)) & 0xff));
    for (int i = 0; i < 28; ++i) f.put(static_cast<char>(i));
  }
  FakePsi psi;
  psi.hashes = {3, 4};
  PsiMatrixReport rep;
  auto m =
      PsiMatrix(psi.hashes, psi.Fn(), path, kFp, {}, nullptr, nullptr, &rep);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_TRUE(rep.load.stale_version);
  EXPECT_EQ(rep.from_file, 0);
  EXPECT_EQ(psi.calls.load(), 3);
  psi.ExpectMatrices(*m);
  // Rewritten in the current format: the next run reads every pair.
  EXPECT_EQ(std::filesystem::file_size(path), 16u + 3u * 36u);
  FakePsi again;
  again.hashes = psi.hashes;
  auto m2 = PsiMatrix(again.hashes, again.Fn(), path, kFp, {}, nullptr, nullptr,
                      &rep);
  ASSERT_TRUE(m2.ok());
  EXPECT_FALSE(rep.load.stale_version);
  EXPECT_EQ(rep.from_file, 3);
  EXPECT_EQ(again.calls.load(), 0);
  again.ExpectMatrices(*m2);
}

}  // namespace
}  // namespace roomcat::eval
