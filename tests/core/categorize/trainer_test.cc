// TrainModel and the incremental UpdateModel on a small procedural dataset.

#include "core/categorize/trainer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <set>

#include <gtest/gtest.h>

#include "core/categorize/model.h"
#include "core/laser/vocabulary_proto.h"
#include "core/lmvg/lmvg_proto.h"
#include "core/matching/graph_matcher.h"
#include "core/sim/dataset.h"
#include "tests/testing/procedural_rooms.h"
#include "tests/testing/temp_dir.h"

namespace roomcat::categorize {
namespace {

constexpr int kTourScans = 80;

class TrainerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new roomcat::testing::TempDir;
    auto rooms = roomcat::testing::BuildProceduralRooms(
        dir_->path() / "dataset", {.seed = 11, .scans_per_tour = kTourScans, .threads = 2});
    ASSERT_TRUE(rooms.ok()) << rooms.status().ToString();
    rooms_ = new std::vector<sim::DatasetRoom>(std::move(*rooms));
  }
  static void TearDownTestSuite() {
    delete rooms_;
    delete dir_;
  }

  // Rooms whose index i satisfies pick(i).
  static std::vector<TrainingRoom> Rooms(const std::function<bool(std::size_t)>& pick) {
    return roomcat::testing::TrainingRoomsOf(*rooms_, pick);
  }

  static TrainerOptions Options() {
    TrainerOptions o;
    o.runtime.pipeline.local_map.scans_per_map = kTourScans;
    return o;
  }

  static roomcat::testing::TempDir* dir_;
  static std::vector<sim::DatasetRoom>* rooms_;
};

roomcat::testing::TempDir* TrainerTest::dir_ = nullptr;
std::vector<sim::DatasetRoom>* TrainerTest::rooms_ = nullptr;

std::multiset<std::string> SerializedLaserExemplars(const RoomModel& m) {
  std::multiset<std::string> out;
  for (std::size_t i = 0; i < m.laser_exemplars.size(); ++i) {
    out.insert(std::to_string(m.laser_categories[i]) + ":" +
               lmvg::ToProto(m.laser_exemplars[i]).SerializeAsString());
  }
  return out;
}

// ψ of `g` to each of the model's laser exemplars, grouped by category (what
// the runtime's vote starts from), computed with a matcher of its own.
Result<std::vector<std::vector<double>>> PsiByCategory(const RoomModel& model, const lmvg::Graph& g,
                                                       const matching::MatchingOptions& options) {
  RC_ASSIGN_OR_RETURN(auto matcher, matching::MakeFastMatcher(options));
  std::vector<std::vector<double>> psi(model.categories.size());
  for (std::size_t e = 0; e < model.laser_exemplars.size(); ++e) {
    RC_ASSIGN_OR_RETURN(matching::MatchResult m, matcher->Match(g, model.laser_exemplars[e]));
    psi[model.laser_categories[e]].push_back(m.psi);
  }
  return psi;
}

TEST(LaserTemperatureTest, AnLmvgIsNeverScoredAgainstItsOwnRoomsExemplars) {
  // Four LMVGs, one per room, categories {0, 0, 1, 1}, all exemplars. ψ to
  // itself is 1, to its category-mate 0.3, across categories 0.5: without its
  // own copy every LMVG looks more like the other category, so the honest τ
  // is large (flat); an own copy would make the true category win and τ small.
  const int n = 4;
  std::vector<double> m(n * n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) m[a * n + b] = a == b ? 1.0 : (a / 2 == b / 2 ? 0.3 : 0.5);
  auto psi = std::move(learning::DenseAffinityProvider::Create(n, m)).value();
  const std::vector<learning::ElementId> scored = {0, 1, 2, 3};
  const std::vector<CategoryId> labels = {0, 0, 1, 1};
  const std::vector<std::vector<learning::ElementId>> exemplars = {{0, 1}, {2, 3}};
  auto honest = CalibrateLaserTemperature(*psi, scored, labels, exemplars,
                                          [](learning::ElementId e) { return static_cast<int>(e); },
                                          {LaserVote::kMean, LaserVote::kBest});
  auto leaky = CalibrateLaserTemperature(*psi, scored, labels, exemplars,
                                         [](learning::ElementId) { return -1; },
                                         {LaserVote::kMean, LaserVote::kBest});
  ASSERT_TRUE(honest.ok() && leaky.ok()) << honest.status().ToString();
  ASSERT_EQ(honest->size(), 2u);
  for (int v = 0; v < 2; ++v) EXPECT_GT((*honest)[v], 10 * (*leaky)[v]) << "vote " << v;
  auto bad = CalibrateLaserTemperature(*psi, scored, {0}, exemplars,
                                       [](learning::ElementId) { return -1; }, {LaserVote::kMean});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("4 scored LMVGs but 1 labels"), std::string::npos);
}

TEST_F(TrainerTest, UpdateStacksTheNewRoomsOntoTheCurrentExemplars) {
  ThreadPool pool({.num_threads = 2});
  // Rooms are sorted by category: even indices hold one room per category.
  auto even = Rooms([](std::size_t i) { return i % 2 == 0; });
  auto odd = Rooms([](std::size_t i) { return i % 2 == 1; });
  auto first = TrainModel(even, CategorySet::Default(), Options(), &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  ASSERT_TRUE(first->has_laser() && first->has_vision());

  TrainingReport report;
  auto updated = UpdateModel(*first, odd, Options(), &pool, nullptr, &report);
  ASSERT_TRUE(updated.ok()) << updated.status().ToString();
  EXPECT_TRUE(report.incremental);
  EXPECT_EQ(report.rooms, static_cast<int>(odd.size()));
  // The learned vocabulary stays (the exemplar LMVGs were built on it).
  EXPECT_EQ(laser::SerializeVocabulary(updated->vocabulary),
            laser::SerializeVocabulary(first->vocabulary));
  // Well under the size limits: nothing is compressed, so every current
  // exemplar is kept and the new rooms add at least one per category.
  EXPECT_EQ(report.laser_compression_epochs, 0);
  const auto before = SerializedLaserExemplars(*first);
  const auto after = SerializedLaserExemplars(*updated);
  EXPECT_TRUE(std::includes(after.begin(), after.end(), before.begin(), before.end()));
  EXPECT_GE(after.size(), before.size() + CategorySet::Default().size());
  int vision_before = 0, vision_after = 0;
  for (int c = 0; c < CategorySet::Default().size(); ++c) {
    vision_before += static_cast<int>(first->vision.exemplars[c].rows());
    vision_after += static_cast<int>(updated->vision.exemplars[c].rows());
  }
  EXPECT_GT(vision_after, vision_before);
  EXPECT_GT(updated->vision.temperature, 0);
  // It knows every room it has learned from.
  std::vector<std::string> all;
  for (const auto& r : *rooms_) all.push_back(r.session.session_id);
  std::sort(all.begin(), all.end());
  EXPECT_EQ(updated->training_sessions, all);
  // And it round-trips through the stored form.
  auto back = ModelFromProto(ModelToProto(*updated));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->training_sessions, all);
}

TEST_F(TrainerTest, UpdateCompressesADictionaryThatOutgrowsItsLimit) {
  ThreadPool pool({.num_threads = 2});
  auto first = TrainModel(Rooms([](std::size_t i) { return i % 2 == 0; }), CategorySet::Default(),
                          Options(), &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  int vision_before = 0;
  for (const auto& rows : first->vision.exemplars) vision_before += static_cast<int>(rows.rows());
  // The new rooms' exemplars would take the vision dictionary past the limit.
  TrainerOptions tight = Options();
  tight.max_vision_exemplars = vision_before + 1;
  TrainingReport report;
  auto updated = UpdateModel(*first, Rooms([](std::size_t i) { return i % 2 == 1; }), tight,
                             &pool, nullptr, &report);
  ASSERT_TRUE(updated.ok()) << updated.status().ToString();
  EXPECT_GT(report.vision_compression_epochs, 0);
  int vision_after = 0;
  for (const auto& rows : updated->vision.exemplars) {
    EXPECT_GE(rows.rows(), 1);
    vision_after += static_cast<int>(rows.rows());
  }
  EXPECT_LE(vision_after, tight.max_vision_exemplars);
  EXPECT_EQ(report.vision_exemplars, vision_after);
}

TEST_F(TrainerTest, AnIncompressibleDictionaryIsRefusedAndNamesItsLimit) {
  ThreadPool pool({.num_threads = 2});
  auto first = TrainModel(Rooms([](std::size_t i) { return i % 2 == 0; }), CategorySet::Default(),
                          Options(), &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  // Fewer laser exemplars than MCABE can pick from distinct exemplars: every
  // epoch keeps them all, so the limit cannot be met.
  TrainerOptions tight = Options();
  tight.max_laser_exemplars = CategorySet::Default().size();
  auto updated = UpdateModel(*first, Rooms([](std::size_t i) { return i % 2 == 1; }), tight,
                             &pool);
  EXPECT_EQ(updated.status().code(), StatusCode::kFailedPrecondition)
      << updated.status().ToString();
  EXPECT_NE(updated.status().message().find("max_laser_exemplars"), std::string::npos)
      << updated.status().ToString();
}

TEST_F(TrainerTest, UpdateOfOneCategoryKeepsTheOthersExemplars) {
  ThreadPool pool({.num_threads = 2});
  auto first = TrainModel(Rooms([](std::size_t i) { return i % 2 == 0; }), CategorySet::Default(),
                          Options(), &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  // Only the last odd room (one category) is new.
  const std::size_t last = rooms_->size() % 2 == 0 ? rooms_->size() - 1 : rooms_->size() - 2;
  auto one = Rooms([&](std::size_t i) { return i == last; });
  ASSERT_EQ(one.size(), 1u);
  auto updated = UpdateModel(*first, one, Options(), &pool);
  ASSERT_TRUE(updated.ok()) << updated.status().ToString();
  const CategoryId changed = one[0].category;
  for (int c = 0; c < CategorySet::Default().size(); ++c) {
    const auto n = [&](const RoomModel& m) {
      return std::count(m.laser_categories.begin(), m.laser_categories.end(), c);
    };
    if (c == changed) {
      EXPECT_GT(n(*updated), n(*first)) << CategorySet::Default().name(c);
    } else {
      EXPECT_EQ(n(*updated), n(*first)) << CategorySet::Default().name(c);
      EXPECT_EQ(updated->vision.exemplars[c], first->vision.exemplars[c]);
    }
  }
  // One category's parts (or LMVGs) cannot calibrate τ for all six: it is kept.
  EXPECT_EQ(updated->vision.temperature, first->vision.temperature);
  EXPECT_EQ(updated->laser_temperature_mean, first->laser_temperature_mean);
  EXPECT_EQ(updated->laser_temperature_best, first->laser_temperature_best);
}

TEST_F(TrainerTest, UpdateRefusesWhatHasNoIncrementalForm) {
  ThreadPool pool({.num_threads = 2});
  auto even = Rooms([](std::size_t i) { return i % 2 == 0; });
  auto first = TrainModel(even, CategorySet::Default(), Options(), &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  TrainerOptions ap = Options();
  ap.method = DictionaryMethod::kAffinityPropagation;
  auto r = UpdateModel(*first, even, ap, &pool);
  EXPECT_EQ(r.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(r.status().message().find("affinity propagation"), std::string::npos);
  EXPECT_EQ(UpdateModel(RoomModel{}, even, Options(), &pool).status().code(),
            StatusCode::kFailedPrecondition);
  EXPECT_EQ(UpdateModel(*first, {}, Options(), &pool).status().code(),
            StatusCode::kInvalidArgument);
  TrainingRoom bad = even[0];
  bad.category = 99;
  auto out_of_range = UpdateModel(*first, {bad}, Options(), &pool);
  EXPECT_EQ(out_of_range.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(out_of_range.status().message().find("99"), std::string::npos);
}

TEST_F(TrainerTest, ACancelledUpdateStopsWithCancelled) {
  ThreadPool pool({.num_threads = 2});
  auto first = TrainModel(Rooms([](std::size_t i) { return i % 2 == 0; }), CategorySet::Default(),
                          Options(), &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  std::atomic<int> polls{0};
  // Stops at the third check: after some work has begun.
  auto r = UpdateModel(*first, Rooms([](std::size_t i) { return i % 2 == 1; }), Options(), &pool,
                       nullptr, nullptr, [&] { return ++polls > 2; });
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled) << r.status().ToString();
}

TEST_F(TrainerTest, TheLaserTemperatureIsLearnedStoredAndUsedWhenAskedFor) {
  ThreadPool pool({.num_threads = 2});
  TrainingReport report;
  auto model = TrainModel(Rooms([](std::size_t) { return true; }), CategorySet::Default(),
                          Options(), &pool, nullptr, &report);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ASSERT_TRUE(model->has_laser());
  EXPECT_GT(model->laser_temperature_mean, 0);
  EXPECT_GT(model->laser_temperature_best, 0);
  EXPECT_EQ(report.laser_temperature_best, model->laser_temperature_best);
  // Stored with the dictionary; a negative τ in a stored one is refused.
  v1::Dictionary proto = ModelToProto(*model);
  auto back = ModelFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->laser_temperature_mean, model->laser_temperature_mean);
  EXPECT_EQ(back->laser_temperature_best, model->laser_temperature_best);
  proto.set_laser_temperature_best_vote(-1);
  auto negative = ModelFromProto(proto);
  ASSERT_FALSE(negative.ok());
  EXPECT_NE(negative.status().message().find("laser_temperature_best_vote"), std::string::npos);

  auto shared = std::make_shared<const RoomModel>(std::move(*model));
  RuntimeOptions plain = Options().runtime;
  plain.laser_vote = LaserVote::kBest;
  RuntimeOptions tempered = plain;
  tempered.laser_temperature = true;
  auto plain_rt = ModelRuntime::Create(shared, plain, &pool);
  auto tempered_rt = ModelRuntime::Create(shared, tempered, &pool);
  ASSERT_TRUE(plain_rt.ok() && tempered_rt.ok());
  auto lmvgs = (*plain_rt)->Lmvgs((*rooms_)[0].session);
  ASSERT_TRUE(lmvgs.ok() && !lmvgs->empty());
  const lmvg::Graph& g = lmvgs->front().graph;
  auto psi = PsiByCategory(*shared, g, plain.matching);
  ASSERT_TRUE(psi.ok()) << psi.status().ToString();
  std::vector<double> mu;
  for (const auto& v : *psi) mu.push_back(LaserCategoryScore(v, LaserVote::kBest));
  auto expected = Softmax(mu, shared->laser_temperature_best);
  auto got = (*tempered_rt)->LaserVote(g);
  auto eq8 = (*plain_rt)->LaserVote(g);
  ASSERT_TRUE(expected.ok() && got.ok() && eq8.ok());
  double differ = 0;
  for (int c = 0; c < got->size(); ++c) {
    EXPECT_NEAR(got->p[c], expected->p[c], 1e-9) << "category " << c;
    differ = std::max(differ, std::abs(got->p[c] - eq8->p[c]));
  }
  EXPECT_GT(differ, 1e-3) << "softmax(μ/τ) should not be eq. (8)'s normalisation";

  // A dictionary without a laser τ (trained before it was calibrated) is
  // refused with the temperature on, and still runs with it off.
  RoomModel old = *shared;
  old.laser_temperature_best = 0;
  auto old_shared = std::make_shared<const RoomModel>(std::move(old));
  auto refused = ModelRuntime::Create(old_shared, tempered, &pool);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("no τ for the best vote"), std::string::npos)
      << refused.status().message();
  EXPECT_TRUE(ModelRuntime::Create(old_shared, plain, &pool).ok());
}

TEST_F(TrainerTest, AnUpdateWithEveryCategoryRecalibratesTheLaserTemperature) {
  ThreadPool pool({.num_threads = 2});
  auto first = TrainModel(Rooms([](std::size_t i) { return i % 2 == 0; }), CategorySet::Default(),
                          Options(), &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  auto all = UpdateModel(*first, Rooms([](std::size_t i) { return i % 2 == 1; }), Options(), &pool);
  ASSERT_TRUE(all.ok()) << all.status().ToString();
  EXPECT_GT(all->laser_temperature_mean, 0);
  EXPECT_NE(all->laser_temperature_mean, first->laser_temperature_mean)
      << "new rooms of every category: τ is recalibrated on them";
}

}  // namespace
}  // namespace roomcat::categorize

namespace roomcat::categorize {
namespace {

// The categorizer's eq. (8) follows RuntimeOptions::laser_vote: for one
// held-in LMVG, the runtime's distribution equals LaserPartDistribution over
// that LMVG's ψ to every exemplar under the configured rule.
TEST_F(TrainerTest, TheRuntimeVotesWithTheConfiguredLaserRule) {
  ThreadPool pool({.num_threads = 2});
  auto model = TrainModel(Rooms([](std::size_t) { return true; }), CategorySet::Default(),
                          Options(), &pool);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  auto shared = std::make_shared<const RoomModel>(std::move(*model));
  RuntimeOptions mean_options = Options().runtime;
  RuntimeOptions best_options = mean_options;
  best_options.laser_vote = LaserVote::kBest;
  ASSERT_EQ(mean_options.laser_vote, LaserVote::kMean) << "the paper's eq. (8) is the default";
  auto mean_rt = ModelRuntime::Create(shared, mean_options, &pool);
  auto best_rt = ModelRuntime::Create(shared, best_options, &pool);
  ASSERT_TRUE(mean_rt.ok() && best_rt.ok());
  auto lmvgs = (*mean_rt)->Lmvgs((*rooms_)[0].session);
  ASSERT_TRUE(lmvgs.ok() && !lmvgs->empty());
  const lmvg::Graph& g = lmvgs->front().graph;

  auto psi = PsiByCategory(*shared, g, mean_options.matching);
  ASSERT_TRUE(psi.ok()) << psi.status().ToString();
  auto mean = LaserPartDistribution(*psi, LaserVote::kMean);
  auto best = LaserPartDistribution(*psi, LaserVote::kBest);
  ASSERT_TRUE(mean.ok() && best.ok());
  double differ = 0;
  for (int c = 0; c < mean->size(); ++c) differ = std::max(differ, std::abs(mean->p[c] - best->p[c]));
  ASSERT_GT(differ, 1e-6) << "this LMVG cannot tell the two rules apart";
  for (LaserVote vote : {LaserVote::kMean, LaserVote::kBest}) {
    auto expected = LaserPartDistribution(*psi, vote);
    auto got = (vote == LaserVote::kMean ? *mean_rt : *best_rt)->LaserVote(g);
    ASSERT_TRUE(expected.ok() && got.ok()) << LaserVoteName(vote);
    ASSERT_EQ(got->size(), expected->size());
    for (int c = 0; c < got->size(); ++c)
      EXPECT_NEAR(got->p[c], expected->p[c], 1e-9) << LaserVoteName(vote) << " category " << c;
  }
}

}  // namespace
}  // namespace roomcat::categorize
