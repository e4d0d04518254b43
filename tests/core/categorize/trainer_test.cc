// TrainModel and the incremental UpdateModel on a small procedural dataset.

#include "core/categorize/trainer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <set>

#include <gtest/gtest.h>

#include "core/categorize/model.h"
#include "core/categorize/recall_balance.h"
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

TEST(LaserBalanceTest, TheBalanceRaisesTheCategoryEquationEightUnderCallsOnOtherRoomsExemplars) {
  // Eight rooms of one LMVG each, categories alternating, all exemplars.
  // ψ within category 0 is 0.5, within category 1 0.35, across 0.4, to
  // itself 1: without its own copy, eq. (8) calls every room category 0, so
  // the balance must raise category 1. With its own copy (a leak: exemplars
  // 8..15 are copies of LMVGs 0..7 from no room) every room is recalled and
  // nothing changes.
  const int n = 8, all = 2 * n;
  std::vector<double> m(all * all);
  for (int a = 0; a < all; ++a) {
    for (int b = 0; b < all; ++b) {
      const int x = a % n, y = b % n;
      m[a * all + b] = x == y ? 1.0 : x % 2 != y % 2 ? 0.4 : x % 2 == 0 ? 0.5 : 0.35;
    }
  }
  auto psi = std::move(learning::DenseAffinityProvider::Create(all, m)).value();
  std::vector<learning::ElementId> scored;
  std::vector<CategoryId> labels;
  std::vector<std::vector<learning::ElementId>> exemplars(2), copies(2);
  for (int i = 0; i < n; ++i) {
    scored.push_back(i);
    labels.push_back(i % 2);
    exemplars[i % 2].push_back(i);
    copies[i % 2].push_back(n + i);
  }
  const auto own_room = [&](learning::ElementId e) { return e < n ? static_cast<int>(e) : -1; };
  const std::vector<LaserRule> rules = {{LaserVote::kMean, 0}, {LaserVote::kMean, 0.05}};
  auto honest = FitLaserRecallBalances(*psi, scored, labels, exemplars, own_room, rules);
  auto leaky = FitLaserRecallBalances(*psi, scored, labels, copies, own_room, rules);
  ASSERT_TRUE(honest.ok() && leaky.ok()) << honest.status().ToString();
  ASSERT_EQ(honest->size(), 2u);
  for (std::size_t r = 0; r < rules.size(); ++r) {
    ASSERT_EQ((*honest)[r].size(), 2u);
    EXPECT_GT((*honest)[r][1], (*honest)[r][0]) << "rule " << r;
    EXPECT_EQ((*leaky)[r], (std::vector<double>{1.0, 1.0})) << "rule " << r;
  }
  // Two LMVGs of one room vote together, so they must share its category.
  auto mixed = FitLaserRecallBalances(
      *psi, scored, labels, exemplars,
      [](learning::ElementId e) { return e == 1 ? 0 : static_cast<int>(e); }, rules);
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.status().message().find("room 0 has LMVGs of categories 0 and 1"),
            std::string::npos)
      << mixed.status().message();
  // Pairs of LMVGs of one category as rooms {0, 2}, {1, 3}, ...: still fitted.
  auto paired = FitLaserRecallBalances(
      *psi, scored, labels, exemplars,
      [](learning::ElementId e) { return static_cast<int>(e % 2 + 2 * (e / 4)); }, rules);
  ASSERT_TRUE(paired.ok()) << paired.status().ToString();
  EXPECT_GT((*paired)[0][1], (*paired)[0][0]);
  auto bad = FitLaserRecallBalances(*psi, scored, {0}, exemplars, own_room, rules);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("8 scored LMVGs but 1 labels"), std::string::npos);
  std::vector<CategoryId> out_of_range = labels;
  out_of_range[3] = 7;
  auto range = FitLaserRecallBalances(*psi, scored, out_of_range, exemplars, own_room, rules);
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.status().message().find("category 7"), std::string::npos);
  auto roomless = FitLaserRecallBalances(*psi, scored, labels, exemplars,
                                         [](learning::ElementId) { return -1; }, rules);
  ASSERT_FALSE(roomless.ok());
  EXPECT_NE(roomless.status().message().find("scored LMVG 0 has no room"), std::string::npos);
}

TEST(LaserBalanceTest, AStdPenaltyReachesTheFitAndIsBoundedInTheOptions) {
  // 25 one-LMVG rooms and one exemplar per category from no room (elements
  // 25, 26), with ψ to them 0.5 and 0.5·e^l: the mean vote gives each room
  // log(p_1 / p_0) = l. The l are those of RecallBalanceTest's Std-penalty
  // case, where the plain fit moves log(w_1 / w_0) to 1.1 (recalls 100 /
  // 60) and λ = 0.5 to 2.6 (80 / 75).
  std::vector<double> l(4, -6.05);
  l.push_back(-2.05);
  for (int i = 0; i < 12; ++i) l.push_back(-1.05);
  for (int i = 0; i < 3; ++i) l.push_back(-2.55);
  for (int i = 0; i < 5; ++i) l.push_back(-8.05);
  const int rooms = static_cast<int>(l.size()), all = rooms + 2;
  std::vector<double> m(all * all, 0.0);
  for (int a = 0; a < all; ++a) m[a * all + a] = 1.0;
  for (int r = 0; r < rooms; ++r) {
    m[r * all + rooms] = m[rooms * all + r] = 0.5;
    m[r * all + rooms + 1] = m[(rooms + 1) * all + r] = 0.5 * std::exp(l[r]);
  }
  auto psi = std::move(learning::DenseAffinityProvider::Create(all, m)).value();
  std::vector<learning::ElementId> scored;
  std::vector<CategoryId> labels;
  for (int r = 0; r < rooms; ++r) {
    scored.push_back(r);
    labels.push_back(r < 5 ? 0 : 1);
  }
  const std::vector<std::vector<learning::ElementId>> exemplars = {{rooms}, {rooms + 1}};
  const auto room_of = [&](learning::ElementId e) { return e < rooms ? static_cast<int>(e) : -1; };
  const std::vector<LaserRule> rules = {{LaserVote::kMean, 0}};
  auto plain = FitLaserRecallBalances(*psi, scored, labels, exemplars, room_of, rules);
  auto even = FitLaserRecallBalances(*psi, scored, labels, exemplars, room_of, rules, 0.5);
  ASSERT_TRUE(plain.ok() && even.ok()) << plain.status().ToString() << even.status().ToString();
  EXPECT_NEAR(std::log((*plain)[0][1] / (*plain)[0][0]), 1.1, 1e-9);
  EXPECT_NEAR(std::log((*even)[0][1] / (*even)[0][0]), 2.6, 1e-9);

  TrainerOptions options;
  EXPECT_TRUE(options.Validate().ok());
  for (double bad : {-0.5, 101.0, std::nan("")}) {
    options.laser_balance_std_penalty = bad;
    const Status s = options.Validate();
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.message().find("laser_balance_std_penalty must be in [0, 100]"),
              std::string::npos)
        << s.message();
  }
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
  TrainerOptions mcabe = Options();
  mcabe.vision_method = DictionaryMethod::kMcabe;  // the paper's online mode
  auto first = TrainModel(Rooms([](std::size_t i) { return i % 2 == 0; }), CategorySet::Default(),
                          mcabe, &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  int vision_before = 0;
  for (const auto& rows : first->vision.exemplars) vision_before += static_cast<int>(rows.rows());
  // The new rooms' exemplars would take the vision dictionary past the limit.
  TrainerOptions tight = mcabe;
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

// The vision rows of a model, per category, each row as its bytes: equal
// multisets mean the same exemplars in any order.
std::vector<std::multiset<std::string>> VisionRows(const RoomModel& m) {
  std::vector<std::multiset<std::string>> out;
  for (const auto& rows : m.vision.exemplars) {
    std::multiset<std::string> set;
    for (Eigen::Index r = 0; r < rows.rows(); ++r) {
      const Eigen::RowVectorXf row = rows.row(r);
      set.emplace(reinterpret_cast<const char*>(row.data()), row.size() * sizeof(float));
    }
    out.push_back(std::move(set));
  }
  return out;
}

TEST_F(TrainerTest, TheDefaultVisionDictionaryKeepsEveryTrainingPartUpToItsBound) {
  ThreadPool pool({.num_threads = 2});
  const auto rooms = Rooms([](std::size_t) { return true; });
  ASSERT_EQ(Options().vision_method, DictionaryMethod::kGreedy);
  TrainingReport all;
  auto greedy = TrainModel(rooms, CategorySet::Default(), Options(), &pool, nullptr, &all);
  ASSERT_TRUE(greedy.ok()) << greedy.status().ToString();
  ASSERT_GT(all.vision_parts, 0);
  EXPECT_EQ(all.vision_exemplars, all.vision_parts);

  // Beyond the bound: each category keeps its share (at least one), seeded.
  TrainerOptions bounded = Options();
  bounded.max_vision_exemplars = all.vision_parts / 3;
  TrainingReport cut;
  auto small = TrainModel(rooms, CategorySet::Default(), bounded, &pool, nullptr, &cut);
  ASSERT_TRUE(small.ok()) << small.status().ToString();
  EXPECT_LE(cut.vision_exemplars, bounded.max_vision_exemplars);
  EXPECT_GE(cut.vision_exemplars, bounded.max_vision_exemplars - CategorySet::Default().size());
  const auto full_rows = VisionRows(*greedy);
  const auto cut_rows = VisionRows(*small);
  for (int c = 0; c < CategorySet::Default().size(); ++c) {
    const auto share = static_cast<double>(full_rows[c].size()) * bounded.max_vision_exemplars /
                       all.vision_parts;
    EXPECT_GE(cut_rows[c].size(), 1u);
    EXPECT_NEAR(static_cast<double>(cut_rows[c].size()), share, 1.0) << "category " << c;
    // A subsample of that category's parts, nothing else.
    EXPECT_TRUE(std::includes(full_rows[c].begin(), full_rows[c].end(), cut_rows[c].begin(),
                              cut_rows[c].end()))
        << "category " << c;
  }
  auto again = TrainModel(rooms, CategorySet::Default(), bounded, &pool);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(VisionRows(*again), cut_rows);

  // The paper's MCABE stays one option away, and compresses.
  TrainerOptions mcabe = Options();
  mcabe.vision_method = DictionaryMethod::kMcabe;
  TrainingReport compressed;
  ASSERT_TRUE(TrainModel(rooms, CategorySet::Default(), mcabe, &pool, nullptr, &compressed).ok());
  EXPECT_LT(compressed.vision_exemplars, all.vision_parts);
}

TEST_F(TrainerTest, AGreedyUpdateHoldsTheSameVisionExemplarsAsGreedyFromScratch) {
  ThreadPool pool({.num_threads = 2});
  auto first = TrainModel(Rooms([](std::size_t i) { return i % 2 == 0; }), CategorySet::Default(),
                          Options(), &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  auto updated = UpdateModel(*first, Rooms([](std::size_t i) { return i % 2 == 1; }), Options(),
                             &pool);
  ASSERT_TRUE(updated.ok()) << updated.status().ToString();
  auto scratch = TrainModel(Rooms([](std::size_t) { return true; }), CategorySet::Default(),
                            Options(), &pool);
  ASSERT_TRUE(scratch.ok()) << scratch.status().ToString();
  EXPECT_EQ(VisionRows(*updated), VisionRows(*scratch));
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
  ASSERT_EQ(first->laser_balance.size(), 4u);
  ASSERT_EQ(updated->laser_balance.size(), first->laser_balance.size());
  for (std::size_t i = 0; i < first->laser_balance.size(); ++i) {
    EXPECT_EQ(updated->laser_balance[i].weight, first->laser_balance[i].weight);
  }
}

TEST_F(TrainerTest, UpdateRefusesWhatHasNoIncrementalForm) {
  ThreadPool pool({.num_threads = 2});
  auto even = Rooms([](std::size_t i) { return i % 2 == 0; });
  auto first = TrainModel(even, CategorySet::Default(), Options(), &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  TrainerOptions ap = Options();
  ap.vision_method = DictionaryMethod::kAffinityPropagation;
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

TEST_F(TrainerTest, TheLaserRecallBalanceIsLearnedStoredAndUsedWhenAskedFor) {
  ThreadPool pool({.num_threads = 2});
  auto model = TrainModel(Rooms([](std::size_t) { return true; }), CategorySet::Default(),
                          Options(), &pool);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ASSERT_TRUE(model->has_laser());
  const int k = CategorySet::Default().size();
  ASSERT_EQ(model->laser_balance.size(), 4u) << "mean / best vote, τ off / on";
  for (LaserVote vote : {LaserVote::kMean, LaserVote::kBest}) {
    for (bool temperature : {false, true}) {
      const std::vector<double>* b = model->laser_balance_for(vote, temperature);
      ASSERT_NE(b, nullptr) << LaserVoteName(vote) << " " << temperature;
      ASSERT_EQ(static_cast<int>(b->size()), k);
      for (double w : *b) EXPECT_GT(w, 0);
    }
  }
  // Stored with the dictionary, and read back as it was.
  v1::Dictionary proto = ModelToProto(*model);
  auto back = ModelFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->laser_balance.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(back->laser_balance[i].vote, model->laser_balance[i].vote);
    EXPECT_EQ(back->laser_balance[i].temperature, model->laser_balance[i].temperature);
    EXPECT_EQ(back->laser_balance[i].weight, model->laser_balance[i].weight);
  }
  // A stored balance that is wrong is refused by name.
  const auto refused_with = [&](const std::function<void(v1::Dictionary&)>& spoil) {
    v1::Dictionary bad = proto;
    spoil(bad);
    auto r = ModelFromProto(bad);
    return r.ok() ? std::string("accepted") : r.status().message();
  };
  EXPECT_NE(refused_with([](v1::Dictionary& d) {
              d.mutable_laser_recall_balance(1)->set_weight(2, -1);
            }).find("laser_recall_balance[1] weight of bathroom"),
            std::string::npos);
  EXPECT_NE(refused_with([](v1::Dictionary& d) {
              d.mutable_laser_recall_balance(0)->add_weight(1);
            }).find("7 weights for 6 categories"),
            std::string::npos);
  EXPECT_NE(refused_with([](v1::Dictionary& d) {
              d.mutable_laser_recall_balance(2)->set_vote("median");
            }).find("median"),
            std::string::npos);
  EXPECT_NE(refused_with([](v1::Dictionary& d) {
              *d.add_laser_recall_balance() = d.laser_recall_balance(0);
            }).find("repeats the mean vote"),
            std::string::npos);
  EXPECT_NE(refused_with([](v1::Dictionary& d) {
              d.mutable_laser_recall_balance(0)->set_weight(0, 1e300);
            }).find("weight of living_room = 1e+300; it must be in [1e-6, 1e6]"),
            std::string::npos);
  EXPECT_NE(refused_with([](v1::Dictionary& d) {
              d.set_laser_temperature_best_vote(0);
            }).find("best vote with temperature on, but the dictionary has no τ"),
            std::string::npos);
  EXPECT_NE(refused_with([](v1::Dictionary& d) { d.clear_laser_exemplars(); })
                .find("no laser exemplars"),
            std::string::npos);

  // With laser.balance on, the room's laser answer is the soft vote weighted
  // by the rule's balance, and the fused answer pools that. The learned
  // weights may be near 1 on these few rooms, so the mean vote's are set by
  // hand here to make the difference visible.
  std::vector<double>& weights = model->laser_balance[0].weight;
  ASSERT_EQ(model->laser_balance[0].vote, LaserVote::kMean);
  ASSERT_FALSE(model->laser_balance[0].temperature);
  weights.assign(k, 1.0);
  weights[0] = std::exp(1.5);
  auto shared = std::make_shared<const RoomModel>(std::move(*model));
  RuntimeOptions plain = Options().runtime;
  plain.laser_balance = LearnedUse::kOff;
  plain.fusion_weight = LearnedUse::kOff;  // the dictionary's single w (fusion: its own test)
  plain.fused_balance = LearnedUse::kOff;
  RuntimeOptions balanced = plain;
  balanced.laser_balance = LearnedUse::kRequired;
  auto plain_rt = ModelRuntime::Create(shared, plain, &pool);
  auto balanced_rt = ModelRuntime::Create(shared, balanced, &pool);
  ASSERT_TRUE(plain_rt.ok() && balanced_rt.ok());
  EXPECT_TRUE((*plain_rt)->laser_balance().empty());
  EXPECT_EQ((*balanced_rt)->laser_balance(), *shared->laser_balance_for(LaserVote::kMean, false));
  const sensor::RoomSession& session = (*rooms_)[0].session;
  auto a = CategorizeSession(**plain_rt, session);
  auto b = CategorizeSession(**balanced_rt, session);
  ASSERT_TRUE(a.ok() && b.ok()) << a.status().ToString() << b.status().ToString();
  ASSERT_TRUE(a->laser.available);
  auto expected = ApplyRecallBalance(a->laser, (*balanced_rt)->laser_balance());
  ASSERT_TRUE(expected.ok());
  auto fused = Fuse(*expected, a->vision, shared->laser_weight);
  ASSERT_TRUE(fused.ok());
  double moved = 0;
  for (int c = 0; c < k; ++c) {
    EXPECT_NEAR(b->laser.p[c], expected->p[c], 1e-12) << c;
    EXPECT_NEAR(b->fused.p[c], fused->p[c], 1e-12) << c;
    EXPECT_DOUBLE_EQ(b->vision.p[c], a->vision.p[c]) << c;
    moved = std::max(moved, std::abs(b->laser.p[c] - a->laser.p[c]));
  }
  EXPECT_GT(moved, 1e-3) << "the balance should change the laser answer";

  // A dictionary trained before the balance was fitted is refused with it
  // on, naming the rule, and still runs with it off.
  RoomModel old = *shared;
  old.laser_balance.clear();
  auto old_shared = std::make_shared<const RoomModel>(std::move(old));
  auto refused = ModelRuntime::Create(old_shared, balanced, &pool);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("none for the mean vote with laser.temperature off"),
            std::string::npos)
      << refused.status().message();
  EXPECT_TRUE(ModelRuntime::Create(old_shared, plain, &pool).ok());
}

TEST_F(TrainerTest, AnUpdateWithEveryCategoryRecalibratesTheLaserTemperature) {
  ThreadPool pool({.num_threads = 2});
  auto first = TrainModel(Rooms([](std::size_t i) { return i % 2 == 0; }), CategorySet::Default(),
                          Options(), &pool);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  // The current balance of the mean vote, set by hand: LR at the top of
  // the trainer's grid (log w = 3), the others at 1.
  RoomModel current = *first;
  ASSERT_EQ(current.laser_balance.size(), 4u);
  ASSERT_EQ(current.laser_balance[0].vote, LaserVote::kMean);
  ASSERT_FALSE(current.laser_balance[0].temperature);
  current.laser_balance[0].weight.assign(CategorySet::Default().size(), 1.0);
  current.laser_balance[0].weight[0] = std::exp(3.0);
  auto all = UpdateModel(current, Rooms([](std::size_t i) { return i % 2 == 1; }), Options(), &pool);
  ASSERT_TRUE(all.ok()) << all.status().ToString();
  EXPECT_GT(all->laser_temperature_mean, 0);
  EXPECT_NE(all->laser_temperature_mean, first->laser_temperature_mean)
      << "new rooms of every category: τ is recalibrated on them";
  // The balance is refitted with it for every rule, and blended with the
  // current one by room counts (6 and 6): LR's log-weight moves to the mean
  // of 3 and the new rooms' fit, within [-3, 3], so into [0, 3); it stays at
  // 3 only if the new rooms alone would put it there.
  ASSERT_EQ(all->laser_balance.size(), 4u);
  for (const LaserBalance& b : all->laser_balance) {
    EXPECT_EQ(b.weight.size(), static_cast<std::size_t>(CategorySet::Default().size()));
  }
  const double lr = std::log(all->laser_balance[0].weight[0]);
  EXPECT_GE(lr, 0.0 - 1e-9);
  EXPECT_LT(lr, 3.0 - 1e-9) << "the new rooms' fit moves the blended weight";
  for (std::size_t c = 1; c < all->laser_balance[0].weight.size(); ++c) {
    const double v = std::log(all->laser_balance[0].weight[c]);
    EXPECT_LE(std::abs(v), 1.5 + 1e-9) << "half of a fit within [-3, 3], category " << c;
  }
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

namespace roomcat::categorize {
namespace {

// docs/spec.md §10.1: training learns w and the fused balance per laser rule;
// the runtime serves them by default, a dictionary without them still serves
// with its single w, and a config that requires them refuses it by name.
TEST_F(TrainerTest, FusionIsLearnedPerLaserRuleAndServedByDefault) {
  ThreadPool pool({.num_threads = 2});
  TrainingReport report;
  auto model = TrainModel(Rooms([](std::size_t) { return true; }), CategorySet::Default(),
                          Options(), &pool, nullptr, &report);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ASSERT_TRUE(model->has_laser() && model->has_vision());
  const int k = CategorySet::Default().size();
  int rules = 2 + (model->laser_temperature_mean > 0) + (model->laser_temperature_best > 0);
  ASSERT_EQ(static_cast<int>(model->fusion.size()), 2 * rules) << "each rule, balance off / on";
  EXPECT_EQ(report.fusion.size(), model->fusion.size());
  for (const FusionCalibration& f : model->fusion) {
    EXPECT_TRUE(f.weight_fitted);
    EXPECT_GE(f.laser_weight, 0);
    EXPECT_LE(f.laser_weight, 1);
    EXPECT_GT(f.rooms, 0);
    EXPECT_EQ(static_cast<int>(f.fused_balance.size()), k);
  }
  const FusionCalibration* served = model->fusion_for(LaserVote::kMean, false, true);
  ASSERT_NE(served, nullptr);
  EXPECT_DOUBLE_EQ(model->laser_weight, served->laser_weight)
      << "servers that read only laser_weight get the default rule's w";

  // Stored with the dictionary and read back as it was.
  auto back = ModelFromProto(ModelToProto(*model));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->fusion.size(), model->fusion.size());
  for (std::size_t i = 0; i < model->fusion.size(); ++i) {
    EXPECT_EQ(back->fusion[i].vote, model->fusion[i].vote);
    EXPECT_EQ(back->fusion[i].laser_balance, model->fusion[i].laser_balance);
    EXPECT_DOUBLE_EQ(back->fusion[i].laser_weight, model->fusion[i].laser_weight);
    EXPECT_EQ(back->fusion[i].fused_balance, model->fusion[i].fused_balance);
  }

  // The default runtime: laser balance, learned w and fused balance.
  auto shared = std::make_shared<const RoomModel>(std::move(*model));
  auto rt = ModelRuntime::Create(shared, Options().runtime, &pool);
  ASSERT_TRUE(rt.ok()) << rt.status().ToString();
  EXPECT_FALSE((*rt)->laser_balance().empty());
  EXPECT_DOUBLE_EQ((*rt)->fusion_weight(), served->laser_weight);
  EXPECT_EQ((*rt)->fused_balance(), served->fused_balance);
  RuntimeOptions paper = Options().runtime;
  paper.laser_balance = paper.fusion_weight = paper.fused_balance = LearnedUse::kOff;
  auto plain = ModelRuntime::Create(shared, paper, &pool);
  ASSERT_TRUE(plain.ok());
  const sensor::RoomSession& session = (*rooms_)[0].session;
  auto a = CategorizeSession(**plain, session);
  auto b = CategorizeSession(**rt, session);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(a->laser.available && a->vision.available);
  auto laser = ApplyRecallBalance(a->laser, (*rt)->laser_balance());
  ASSERT_TRUE(laser.ok());
  auto pooled = Fuse(*laser, a->vision, served->laser_weight);
  ASSERT_TRUE(pooled.ok());
  auto expected = ApplyRecallBalance(*pooled, served->fused_balance);
  ASSERT_TRUE(expected.ok());
  for (int c = 0; c < k; ++c) EXPECT_NEAR(b->fused.p[c], expected->p[c], 1e-12) << c;

  // A dictionary from before fusion was learned serves with its single w...
  RoomModel old = *shared;
  old.fusion.clear();
  old.laser_weight = 0.7;
  auto old_shared = std::make_shared<const RoomModel>(std::move(old));
  auto old_rt = ModelRuntime::Create(old_shared, Options().runtime, &pool);
  ASSERT_TRUE(old_rt.ok()) << old_rt.status().ToString();
  EXPECT_DOUBLE_EQ((*old_rt)->fusion_weight(), 0.7);
  EXPECT_TRUE((*old_rt)->fused_balance().empty());
  // ...and is refused by a config that requires either, naming it.
  for (auto field : {&RuntimeOptions::fusion_weight, &RuntimeOptions::fused_balance}) {
    RuntimeOptions required = Options().runtime;
    required.*field = LearnedUse::kRequired;
    auto refused = ModelRuntime::Create(old_shared, required, &pool);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.status().code(), StatusCode::kFailedPrecondition);
    const std::string name =
        field == &RuntimeOptions::fusion_weight ? "fusion.learned_weight" : "fusion.balance";
    EXPECT_NE(refused.status().message().find(name), std::string::npos)
        << refused.status().message();
    EXPECT_NE(refused.status().message().find("mean vote"), std::string::npos);
  }
}

TEST_F(TrainerTest, AFixedLaserWeightIsEveryRulesWeight) {
  ThreadPool pool({.num_threads = 2});
  TrainerOptions o = Options();
  o.learn_laser_weight = false;
  o.laser_weight = 0.3;
  auto model = TrainModel(Rooms([](std::size_t) { return true; }), CategorySet::Default(), o,
                          &pool);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ASSERT_FALSE(model->fusion.empty());
  EXPECT_DOUBLE_EQ(model->laser_weight, 0.3);
  for (const FusionCalibration& f : model->fusion) {
    EXPECT_DOUBLE_EQ(f.laser_weight, 0.3);
    EXPECT_FALSE(f.weight_fitted);
    EXPECT_FALSE(f.fused_balance.empty()) << "the fused balance is fitted at the fixed w";
  }
  auto back = ModelFromProto(ModelToProto(*model));
  ASSERT_TRUE(back.ok());
  EXPECT_FALSE(back->fusion.front().weight_fitted);
}

}  // namespace
}  // namespace roomcat::categorize
