#include "core/eval/laser_variants.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/matching/graph_matcher.h"
#include "tests/testing/lmvg_fixtures.h"

namespace roomcat::eval {
namespace {

using categorize::DictionaryMethod;
using matching::PsiNormalization;

TEST(PsiNormalizationTest, MinNormalisationLiftsUnequalSizesOnly) {
  // A graph against itself scores |G|² under both (f1 = f2 = 1 on the
  // identity); against a bigger graph the product shrinks with the bigger
  // one's size, min² does not.
  matching::MatchingOptions min_options;
  min_options.psi_normalization = PsiNormalization::kMinSquared;
  auto min = matching::MakeFastMatcher(min_options);
  auto product = matching::MakeFastMatcher({});
  ASSERT_TRUE(min.ok() && product.ok());
  const lmvg::Graph small = testing::RandomGraph(6, 11);
  const lmvg::Graph big = testing::RandomGraph(30, 12);
  for (const lmvg::Graph* g : {&small, &big}) {
    auto a = (*min)->Match(*g, *g);
    auto b = (*product)->Match(*g, *g);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_DOUBLE_EQ(a->psi, b->psi);
    EXPECT_DOUBLE_EQ(a->score, static_cast<double>(g->size()) * g->size());
  }
  auto a = (*min)->Match(small, big);
  auto b = (*product)->Match(small, big);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_DOUBLE_EQ(a->score, b->score);  // same matching, other divisor
  EXPECT_NEAR(a->psi, std::min(1.0, b->psi * 30.0 / 6.0), 1e-12);
  EXPECT_GT(a->psi, b->psi);
}

TEST(PsiNormalizationTest, CachedScoresGiveExactlyWhatTheMatcherOptionGives) {
  // The evaluation derives every variant from the product matcher's raw
  // scores; the product (roomcatd) computes ψ with the option set. They must
  // agree, or the measured variant is not the one the service would run.
  std::vector<lmvg::Graph> graphs;
  for (int i = 0; i < 5; ++i)
    graphs.push_back(testing::RandomGraph(4 + 5 * i, 7 + i));
  auto product = matching::MakeFastMatcher({});
  ASSERT_TRUE(product.ok());
  const int n = static_cast<int>(graphs.size());
  std::vector<double> score(n * n);
  std::vector<int> nodes(n);
  for (int i = 0; i < n; ++i) {
    nodes[i] = graphs[i].size();
    for (int j = 0; j < n; ++j) {
      auto r = (*product)->Match(graphs[i], graphs[j]);
      ASSERT_TRUE(r.ok());
      score[i * n + j] = r->score;
    }
  }
  for (auto mode :
       {PsiNormalization::kProduct, PsiNormalization::kMinSquared}) {
    matching::MatchingOptions o;
    o.psi_normalization = mode;
    auto matcher = matching::MakeFastMatcher(o);
    ASSERT_TRUE(matcher.ok());
    auto m = NormalizedPsi(score, nodes, mode);
    ASSERT_TRUE(m.ok());
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        auto r = (*matcher)->Match(graphs[i], graphs[j]);
        ASSERT_TRUE(r.ok());
        EXPECT_DOUBLE_EQ((*m)[i * n + j], r->psi)
            << matching::PsiNormalizationName(mode) << " " << i << "," << j;
      }
    }
  }
}

TEST(PsiNormalizationTest, MinNormalisationCountsAGraphInsideABiggerOne) {
  // s ≤ about min(n1, n2)², so s / min² stays comparable across sizes where
  // s / (n1 n2) shrinks with the larger graph.
  EXPECT_DOUBLE_EQ(
      matching::NormalizePsi(16, 4, 40, PsiNormalization::kMinSquared), 1.0);
  EXPECT_DOUBLE_EQ(
      matching::NormalizePsi(16, 4, 40, PsiNormalization::kProduct), 0.1);
  EXPECT_DOUBLE_EQ(
      matching::NormalizePsi(8, 4, 40, PsiNormalization::kMinSquared), 0.5);
  EXPECT_EQ(matching::NormalizePsi(5, 0, 4, PsiNormalization::kMinSquared), 0);
  EXPECT_EQ(matching::NormalizePsi(-1, 3, 4, PsiNormalization::kProduct), 0);
}

TEST(PsiNormalizationTest, OptionParsesAndValidates) {
  for (auto mode :
       {PsiNormalization::kProduct, PsiNormalization::kMinSquared}) {
    auto p =
        matching::ParsePsiNormalization(matching::PsiNormalizationName(mode));
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(*p, mode);
  }
  auto bad = matching::ParsePsiNormalization("self");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().ToString().find("self"), std::string::npos);
  matching::MatchingOptions o;
  EXPECT_EQ(o.psi_normalization, PsiNormalization::kProduct);  // the paper's
  o.psi_normalization = static_cast<PsiNormalization>(7);
  EXPECT_FALSE(o.Validate().ok());
}

// Rooms with one LMVG each, in categories 0 (rooms 0–3) and 1 (rooms 4–7).
struct TwoCategories {
  static constexpr int kRooms = 8;
  std::vector<double> m = std::vector<double>(kRooms * kRooms, 0.0);
  std::unique_ptr<learning::DenseAffinityProvider> psi;
  LaserData data;
  static int Cat(int r) { return r < 4 ? 0 : 1; }
  void Set(int a, int b, double v) {
    m[a * kRooms + b] = m[b * kRooms + a] = v;
  }
  void Finish() {
    psi = std::move(learning::DenseAffinityProvider::Create(kRooms, m)).value();
    data.num_categories = 2;
    for (int r = 0; r < kRooms; ++r) {
      data.room_label.push_back(Cat(r));
      data.graph_room.push_back(r);
    }
    data.psi = psi.get();
  }
};

TEST(LaserVariantsTest, CalibrationDividesByTheWithinCategoryMean) {
  // Category 0 is homogeneous (ψ 0.8 among its rooms), category 1 diverse
  // (0.2). Test room 7 (truth 1) has ψ 0.4 to category 0 and 0.3 to the
  // rest of category 1: eq. (8) says 0, the calibrated vote 1
  // (0.4/0.8 < 0.3/0.2).
  TwoCategories w;
  for (int a = 0; a < w.kRooms; ++a) {
    w.Set(a, a, 1.0);
    for (int b = a + 1; b < w.kRooms; ++b) {
      const bool same = w.Cat(a) == w.Cat(b);
      w.Set(a, b, same ? (w.Cat(a) == 0 ? 0.8 : 0.2) : 0.05);
    }
  }
  for (int b = 0; b < 7; ++b) w.Set(7, b, w.Cat(b) == 0 ? 0.4 : 0.3);
  w.Finish();
  const std::vector<int> train = {0, 1, 2, 3, 4, 5, 6}, test = {7};
  LaserModelStats stats;
  auto plain = LaserTrainPredict(w.data, train, test, DictionaryMethod::kGreedy,
                                 {}, &stats);
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_EQ((*plain)[0].Map(), 0);
  EXPECT_EQ(stats.calibration, (std::vector<double>{1.0, 1.0}));
  w.data.calibrate_per_category = true;
  auto cal = LaserTrainPredict(w.data, train, test, DictionaryMethod::kGreedy,
                               {}, &stats);
  ASSERT_TRUE(cal.ok());
  EXPECT_EQ((*cal)[0].Map(), 1);
  ASSERT_EQ(stats.calibration.size(), 2u);
  EXPECT_DOUBLE_EQ(stats.calibration[0], 0.8);  // self-pairs excluded
  EXPECT_DOUBLE_EQ(stats.calibration[1], 0.2);
  EXPECT_NEAR((*cal)[0].p[0] + (*cal)[0].p[1], 1.0, 1e-12);
  // 0.5 / (0.5 + 1.5)
  EXPECT_NEAR((*cal)[0].p[0], 0.25, 1e-12);
}

TEST(LaserVariantsTest, InnerChoiceNeverLooksAtTheOuterTestRoom) {
  // Variant 0: every room uniform. Variant 1: the same, except that room
  // `t` is very similar to the other rooms of its category — visible, and
  // chosen, in every outer fold that trains on t; invisible in t's own fold,
  // where the tie keeps variant 0. A choice that peeked at the outer test
  // room would pick variant 1 there too.
  constexpr int kRooms = 12, kT = 5;
  std::vector<CategoryId> labels;
  std::vector<std::string> flats;
  for (int r = 0; r < kRooms; ++r) {
    labels.push_back(r % 3);
    flats.push_back(std::to_string(r));
  }
  std::vector<double> flat(kRooms * kRooms, 0.5);
  for (int r = 0; r < kRooms; ++r) flat[r * kRooms + r] = 1.0;
  std::vector<double> poisoned = flat;
  for (int b = 0; b < kRooms; ++b) {
    if (b != kT && labels[b] == labels[kT])
      poisoned[kT * kRooms + b] = poisoned[b * kRooms + kT] = 0.95;
  }
  auto p0 =
      std::move(learning::DenseAffinityProvider::Create(kRooms, flat)).value();
  auto p1 = std::move(learning::DenseAffinityProvider::Create(kRooms, poisoned))
                .value();
  LaserData base;
  base.num_categories = 3;
  base.room_label = labels;
  for (int r = 0; r < kRooms; ++r) base.graph_room.push_back(r);
  std::vector<LaserData> variants(2, base);
  variants[0].psi = p0.get();
  variants[1].psi = p1.get();
  const std::vector<int> groups = GroupsOf(flats, FoldScheme::kLeaveOneRoomOut);
  auto folds = MakeFolds(groups);
  ASSERT_TRUE(folds.ok());
  ThreadPool pool({.num_threads = 1});
  auto c = CrossValidateWithInnerChoice(
      variants, groups, *folds, DictionaryMethod::kGreedy, {}, {}, &pool);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  for (size_t f = 0; f < folds->size(); ++f) {
    const bool holds_t = (*folds)[f].test == std::vector<int>{kT};
    EXPECT_EQ(c->fold_variant[f], holds_t ? 0 : 1) << "outer fold " << f;
  }
  EXPECT_EQ(c->times_chosen, (std::vector<int>{1, kRooms - 1}));
  EXPECT_EQ(c->inner_folds_run, kRooms * (kRooms - 1));
  // Room t itself is predicted by variant 0: uniform.
  for (double p : c->rooms[kT].p) EXPECT_NEAR(p, 1.0 / 3, 1e-12);
}

}  // namespace
}  // namespace roomcat::eval

namespace roomcat::eval {
namespace {

TEST(LaserVariantsTest, NamesParseBackToTheSameVariant) {
  for (auto norm : {matching::PsiNormalization::kProduct, matching::PsiNormalization::kMinSquared}) {
    for (bool cal : {false, true}) {
      for (auto vote : {categorize::LaserVote::kMean, categorize::LaserVote::kBest}) {
        const LaserVariant v{norm, cal, vote};
        auto back = ParseLaserVariant(v.Name());
        ASSERT_TRUE(back.ok()) << v.Name() << ": " << back.status().ToString();
        EXPECT_EQ(back->Name(), v.Name());
        EXPECT_EQ(back->normalization, norm);
        EXPECT_EQ(back->calibrate, cal);
        EXPECT_EQ(back->vote, vote);
      }
    }
  }
  EXPECT_EQ(ParseLaserVariant("product+cal+best")->Name(), "product+cal+best");
  for (const char* bad : {"", "best", "product+best+cal", "product+", "max", "product+mean"}) {
    auto r = ParseLaserVariant(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("NORMALISATION[+cal][+best]"), std::string::npos)
        << r.status().message();
  }
}

}  // namespace
}  // namespace roomcat::eval
