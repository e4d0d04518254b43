#include "core/eval/cross_validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>

#include "core/categorize/fusion_calibration.h"
#include "core/eval/fusion_eval.h"

namespace roomcat::eval {
namespace {

using categorize::DictionaryMethod;

// Rooms with one LMVG each, labels cycling over k categories, two rooms
// per flat ("twins"). ψ between different graphs is a constant; ψ of a graph
// to itself and to its twin is 1, so a room is recognised only when its own
// graph (a leak) or — under leave-one-room-out only — its twin is among the
// exemplars.
struct PoisonedLaser {
  int k = 3;
  int rooms = 12;
  std::vector<CategoryId> labels;
  std::vector<std::string> flats;
  std::unique_ptr<learning::DenseAffinityProvider> psi;
  LaserData data;

  PoisonedLaser() {
    for (int r = 0; r < rooms; ++r) {
      labels.push_back(r / 2 % k);  // twins share a category
      flats.push_back("flat" + std::to_string(r / 2));
    }
    std::vector<double> m(rooms * rooms, 0.2);
    for (int a = 0; a < rooms; ++a) {
      for (int b = 0; b < rooms; ++b) {
        if (a / 2 == b / 2) m[a * rooms + b] = 1.0;
      }
    }
    psi = std::move(learning::DenseAffinityProvider::Create(rooms, m)).value();
    data.num_categories = k;
    data.room_label = labels;
    for (int r = 0; r < rooms; ++r) data.graph_room.push_back(r);
    data.psi = psi.get();
  }
};

bool IsUniform(const Distribution& d) {
  for (double p : d.p) {
    if (std::abs(p - 1.0 / d.p.size()) > 1e-12) return false;
  }
  return true;
}

double Sum(const Distribution& d) {
  double s = 0;
  for (double p : d.p) s += p;
  return s;
}

TEST(LaserCvTest, LeaveOneFlatOutNeverSeesTheHeldOutFlat) {
  PoisonedLaser w;
  auto folds = MakeFolds(GroupsOf(w.flats, FoldScheme::kLeaveOneFlatOut));
  ASSERT_TRUE(folds.ok());
  for (DictionaryMethod m :
       {DictionaryMethod::kGreedy, DictionaryMethod::kAffinityPropagation,
        DictionaryMethod::kMcabe}) {
    for (bool temperature : {false, true}) {
      LaserData data = w.data;
      data.calibrate_temperature = temperature;
      auto run = LaserCrossValidate(data, *folds, m,
                                    categorize::TrainerOptions{}, nullptr);
      ASSERT_TRUE(run.ok()) << run.status().ToString();
      for (int r = 0; r < w.rooms; ++r) {
        ASSERT_TRUE(run->rooms[r].available);
        // Any ψ = 1 reaching the vote would tilt it: uniform means no leak.
        EXPECT_TRUE(IsUniform(run->rooms[r]))
            << categorize::DictionaryMethodName(m) << " room " << r
            << (temperature ? " (temperature)" : "");
        EXPECT_NEAR(Sum(run->rooms[r]), 1.0, 1e-12);
      }
    }
    // The recall balance is fitted on training rooms, whose twins may be
    // exemplars, so it may tilt every answer of a fold — but only by its
    // weights: the held-out room's own ψ = 1 never reaches the vote.
    LaserData data = w.data;
    data.balance_recall = true;
    for (const Fold& f : *folds) {
      LaserModelStats stats;
      auto out = LaserTrainPredict(data, f.train, f.test, m, {}, &stats);
      ASSERT_TRUE(out.ok()) << out.status().ToString();
      ASSERT_EQ(stats.balance.size(), static_cast<size_t>(w.k));
      auto expected = categorize::ApplyRecallBalance({std::vector<double>(w.k, 1.0 / w.k), true},
                                         stats.balance);
      ASSERT_TRUE(expected.ok());
      for (const Distribution& d : *out) {
        ASSERT_TRUE(d.available);
        for (int c = 0; c < w.k; ++c)
          EXPECT_NEAR(d.p[c], expected->p[c], 1e-12) << categorize::DictionaryMethodName(m);
      }
    }
  }
}

// Four rooms per category, one LMVG each, every training LMVG an exemplar
// (greedy). ψ within category 0 is 0.5, within category 1 0.35, across 0.4:
// eq. (8)'s mean sends every room to category 0.
struct BiasedLaser {
  int rooms = 8;
  std::unique_ptr<learning::DenseAffinityProvider> psi;
  LaserData data;
  explicit BiasedLaser(int poisoned = -1) {
    std::vector<double> m(rooms * rooms);
    for (int a = 0; a < rooms; ++a) {
      for (int b = 0; b < rooms; ++b) {
        const int ca = a % 2, cb = b % 2;
        m[a * rooms + b] = a == b ? 1.0 : ca != cb ? 0.4 : ca == 0 ? 0.5 : 0.35;
        // A poisoned room looks exactly like category 1 to everything.
        if ((a == poisoned || b == poisoned) && a != b) m[a * rooms + b] = ca == cb ? 0.9 : 0.1;
      }
    }
    psi = std::move(learning::DenseAffinityProvider::Create(rooms, m)).value();
    data.num_categories = 2;
    for (int r = 0; r < rooms; ++r) {
      data.room_label.push_back(r % 2);
      data.graph_room.push_back(r);
    }
    data.psi = psi.get();
  }
};

TEST(LaserCvTest, TheRecallBalanceUndoesACategoryBiasFromTrainingRoomsOnly) {
  BiasedLaser w;
  LaserData plain = w.data;
  auto before = LaserTrainPredict(plain, {0, 2, 3, 4, 5, 6, 7}, {1}, DictionaryMethod::kGreedy, {});
  ASSERT_TRUE(before.ok());
  EXPECT_EQ((*before)[0].Map(), 0);  // a category-1 room, called 0
  LaserData balanced = w.data;
  balanced.balance_recall = true;
  LaserModelStats stats;
  auto after = LaserTrainPredict(balanced, {0, 2, 3, 4, 5, 6, 7}, {1}, DictionaryMethod::kGreedy,
                                 {}, &stats);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ((*after)[0].Map(), 1);
  ASSERT_EQ(stats.balance.size(), 2u);
  EXPECT_GT(stats.balance[1] / stats.balance[0], 1.0);
  // The test room's label and its ψ (poisoned) do not move the weights.
  for (int variant = 0; variant < 2; ++variant) {
    BiasedLaser p(variant == 1 ? 1 : -1);
    LaserData d = p.data;
    d.balance_recall = true;
    if (variant == 0) d.room_label[1] = 0;
    LaserModelStats s2;
    ASSERT_TRUE(
        LaserTrainPredict(d, {0, 2, 3, 4, 5, 6, 7}, {1}, DictionaryMethod::kGreedy, {}, &s2).ok());
    EXPECT_EQ(s2.balance, stats.balance) << variant;
  }
  LaserData grouped = balanced;
  grouped.room_group = {0, 1};
  auto bad = LaserTrainPredict(grouped, {0, 2, 3, 4, 5, 6, 7}, {1}, DictionaryMethod::kGreedy, {});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("2 fold groups for 8 rooms"), std::string::npos);
}

TEST(LaserCvTest, LeaveOneRoomOutUsesTheTwinButNotTheRoomItself) {
  PoisonedLaser w;
  // Make the twin a different graph: only the room itself has ψ = 1 now, so
  // under leave-one-room-out the vote must again be uniform.
  std::vector<double> m(w.rooms * w.rooms, 0.2);
  for (int a = 0; a < w.rooms; ++a) m[a * w.rooms + a] = 1.0;
  auto self_only =
      std::move(learning::DenseAffinityProvider::Create(w.rooms, m)).value();
  LaserData data = w.data;
  data.psi = self_only.get();
  auto folds = MakeFolds(GroupsOf(w.flats, FoldScheme::kLeaveOneRoomOut));
  ASSERT_TRUE(folds.ok());
  auto run =
      LaserCrossValidate(data, *folds, DictionaryMethod::kGreedy, {}, nullptr);
  ASSERT_TRUE(run.ok());
  for (int r = 0; r < w.rooms; ++r) EXPECT_TRUE(IsUniform(run->rooms[r])) << r;

  // With twins (ψ = 1 to the other room of the flat) leave-one-room-out
  // recognises every room: the correlated-flat effect the flat scheme removes.
  auto twin = LaserCrossValidate(w.data, *folds, DictionaryMethod::kGreedy, {},
                                 nullptr);
  ASSERT_TRUE(twin.ok());
  for (int r = 0; r < w.rooms; ++r)
    EXPECT_EQ(twin->rooms[r].Map(), w.labels[r]) << r;
}

TEST(LaserCvTest, IsDeterministicUnderSeedWithAndWithoutThreads) {
  std::mt19937_64 rng(7);
  std::printf("seed 7\n");
  const int n = 18, k = 3;
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> m(n * n);
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b)
      m[a * n + b] = m[b * n + a] = a == b ? 1.0 : u(rng);
  }
  auto psi = std::move(learning::DenseAffinityProvider::Create(n, m)).value();
  LaserData data;
  data.num_categories = k;
  std::vector<std::string> flats;
  for (int r = 0; r < n / 2; ++r) {
    data.room_label.push_back(r % k);
    flats.push_back(std::to_string(r));
  }
  for (int g = 0; g < n; ++g)
    data.graph_room.push_back(g / 2);  // two LMVGs per room
  data.psi = psi.get();
  auto folds = MakeFolds(GroupsOf(flats, FoldScheme::kLeaveOneRoomOut));
  ASSERT_TRUE(folds.ok());
  ThreadPool pool({.num_threads = 1});
  auto a =
      LaserCrossValidate(data, *folds, DictionaryMethod::kMcabe, {}, nullptr);
  auto b =
      LaserCrossValidate(data, *folds, DictionaryMethod::kMcabe, {}, &pool);
  ASSERT_TRUE(a.ok() && b.ok());
  for (size_t r = 0; r < a->rooms.size(); ++r) {
    EXPECT_EQ(a->rooms[r].p, b->rooms[r].p) << r;
    EXPECT_NEAR(Sum(a->rooms[r]), 1.0, 1e-12);
  }
}

TEST(LaserCvTest, TheBestVoteFollowsTheClosestExemplarTheMeanVoteTheCategoryAverage) {
  // Room 0 (category 0) against a greedy dictionary of rooms 1..6: its own
  // category's exemplars are unlike it except one (ψ 0.9, 0, 0: mean 0.3),
  // category 1's are all moderately like it (0.4 each).
  const int n = 7;
  std::vector<double> m(n * n, 0.2);
  for (int a = 0; a < n; ++a) m[a * n + a] = 1.0;
  const double to_room0[n] = {1.0, 0.9, 0.0, 0.0, 0.4, 0.4, 0.4};
  for (int b = 0; b < n; ++b) m[b] = m[b * n] = to_room0[b];
  auto psi = std::move(learning::DenseAffinityProvider::Create(n, m)).value();
  LaserData data;
  data.num_categories = 2;
  data.room_label = {0, 0, 0, 0, 1, 1, 1};
  for (int g = 0; g < n; ++g) data.graph_room.push_back(g);
  data.psi = psi.get();
  const std::vector<int> train = {1, 2, 3, 4, 5, 6};
  auto mean = LaserTrainPredict(data, train, {0}, DictionaryMethod::kGreedy, {});
  data.vote = categorize::LaserVote::kBest;
  auto best = LaserTrainPredict(data, train, {0}, DictionaryMethod::kGreedy, {});
  ASSERT_TRUE(mean.ok() && best.ok());
  EXPECT_NEAR((*mean)[0].p[0], 0.3 / 0.7, 1e-12);
  EXPECT_EQ((*mean)[0].Map(), 1);
  EXPECT_NEAR((*best)[0].p[0], 0.9 / 1.3, 1e-12);
  EXPECT_EQ((*best)[0].Map(), 0);
}

TEST(LaserCvTest, ATemperatureFittedOnTrainingLmvgsSharpensASeparableVote) {
  // Eight rooms, one LMVG each, categories {0,0,0,0,1,1,1,1}: ψ 0.6 within
  // a category, 0.3 across. Eq. (8) gives every room (2/3, 1/3); the training
  // LMVGs (each without its own room) are perfectly separated by μ, so the
  // fitted τ is small and the held-out room's answer close to certain.
  const int n = 8;
  std::vector<double> m(n * n);
  std::vector<CategoryId> labels;
  for (int a = 0; a < n; ++a) {
    labels.push_back(a / 4);
    for (int b = 0; b < n; ++b) m[a * n + b] = a == b ? 1.0 : (a / 4 == b / 4 ? 0.6 : 0.3);
  }
  auto psi = std::move(learning::DenseAffinityProvider::Create(n, m)).value();
  LaserData data;
  data.num_categories = 2;
  data.room_label = labels;
  for (int g = 0; g < n; ++g) data.graph_room.push_back(g);
  data.psi = psi.get();
  const std::vector<int> train = {1, 2, 3, 4, 5, 6, 7};
  auto plain = LaserTrainPredict(data, train, {0}, DictionaryMethod::kGreedy, {});
  ASSERT_TRUE(plain.ok());
  EXPECT_NEAR((*plain)[0].p[0], 2.0 / 3.0, 1e-12);
  data.calibrate_temperature = true;
  LaserModelStats stats;
  auto sharp = LaserTrainPredict(data, train, {0}, DictionaryMethod::kGreedy, {}, &stats);
  ASSERT_TRUE(sharp.ok()) << sharp.status().ToString();
  EXPECT_GT(stats.temperature, 0);
  EXPECT_GT((*sharp)[0].p[0], 0.99);
  EXPECT_NEAR(Sum((*sharp)[0]), 1.0, 1e-9);
}

TEST(LaserCvTest, TheShapeTermBreaksATieOfPsiTowardsTheCategoryOfThatShape) {
  // ψ is 0.5 between every two different LMVGs, so eq. (8) is uniform; the
  // training LMVGs of category 0 are long and narrow, those of category 1
  // square. A narrow held-out LMVG goes to category 0, a square one to 1.
  const int n = 10;
  std::vector<double> m(n * n, 0.5);
  for (int a = 0; a < n; ++a) m[a * n + a] = 1.0;
  auto psi = std::move(learning::DenseAffinityProvider::Create(n, m)).value();
  LaserData data;
  data.num_categories = 2;
  for (int g = 0; g < n; ++g) {
    data.graph_room.push_back(g);
    data.room_label.push_back(g % 2);
    const double wobble = 1.0 + 0.05 * (g / 2);
    data.shape.push_back(g % 2 == 0 ? lmvg::Shape{4.0 * wobble, 0.5 / wobble}
                                    : lmvg::Shape{2.0 * wobble, 1.9 / wobble});
  }
  data.psi = psi.get();
  const std::vector<int> train = {2, 3, 4, 5, 6, 7, 8, 9};
  auto with = LaserTrainPredict(data, train, {0, 1}, DictionaryMethod::kGreedy, {});
  ASSERT_TRUE(with.ok()) << with.status().ToString();
  EXPECT_EQ((*with)[0].Map(), 0);
  EXPECT_EQ((*with)[1].Map(), 1);
  EXPECT_GT((*with)[0].p[0], 0.9);
  EXPECT_NEAR(Sum((*with)[0]), 1.0, 1e-9);
  const std::vector<lmvg::Shape> shapes = data.shape;
  data.shape.clear();
  auto without = LaserTrainPredict(data, train, {0, 1}, DictionaryMethod::kGreedy, {});
  ASSERT_TRUE(without.ok());
  EXPECT_TRUE(IsUniform((*without)[0]));
  data.shape.assign(shapes.begin(), shapes.end() - 1);
  auto bad = LaserTrainPredict(data, train, {0}, DictionaryMethod::kGreedy, {});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("9 shapes for 10 LMVGs"), std::string::npos);
}

// Vision parts: random features; each room's parts also have an exact copy
// inside the room (distance 0) — the poison a leak would find.
VisionData RandomVision(int rooms, int images_per_room, int parts_per_image,
                        int k, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0, 1);
  VisionData d;
  d.num_categories = k;
  const int dim = 5;
  const int n = rooms * images_per_room * parts_per_image;
  d.parts.resize(n, dim);
  int row = 0, image = 0;
  for (int r = 0; r < rooms; ++r) {
    d.room_label.push_back(r % k);
    for (int i = 0; i < images_per_room; ++i, ++image) {
      d.image_room.push_back(r);
      for (int p = 0; p < parts_per_image; ++p, ++row) {
        if (i > 0 && p == 0) {
          d.parts.row(row) = d.parts.row(row - parts_per_image);  // poison copy
        } else {
          for (int c = 0; c < dim; ++c) d.parts(row, c) = g(rng);
        }
        d.part_room.push_back(r);
        d.part_image.push_back(image);
      }
    }
  }
  return d;
}

TEST(VisionCvTest, NeighboursMatchBruteForceAndExcludeOwnAndHeldOutGroups) {
  const uint64_t seed = 11;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const VisionData d = RandomVision(9, 2, 4, 3, seed);
  std::vector<std::string> flats;
  for (int r = 0; r < 9; ++r) flats.push_back(std::to_string(r / 3));
  const std::vector<int> groups = GroupsOf(flats, FoldScheme::kLeaveOneFlatOut);
  ThreadPool pool({.num_threads = 1});
  auto nn = VisionNeighbours::Compute(d, groups, &pool);
  ASSERT_TRUE(nn.ok());
  for (int i = 0; i < nn->num_parts(); ++i) {
    const int gi = groups[d.part_room[i]];
    for (int excluded = -1; excluded < 3; ++excluded) {
      for (int c = 0; c < 3; ++c) {
        float best = -std::numeric_limits<float>::infinity();
        for (int j = 0; j < nn->num_parts(); ++j) {
          const int gj = groups[d.part_room[j]];
          if (gj == gi || gj == excluded || d.room_label[d.part_room[j]] != c)
            continue;
          best = std::max(best, -(d.parts.row(i) - d.parts.row(j)).norm());
        }
        EXPECT_NEAR(nn->Best(i, c, excluded), best, 1e-4)
            << i << " " << c << " " << excluded;
        EXPECT_LT(nn->Best(i, c, excluded),
                  -1e-3);  // never the poison copy (distance 0)
      }
    }
  }
}

// 30 rooms × 3 images × 4 parts = 360 parts: two blocks of the pass.
TEST(VisionCvTest, NeighboursReportEachBlockOnceAndProgressChangesNothing) {
  const VisionData d = RandomVision(30, 3, 4, 3, 7);
  std::vector<std::string> flats;
  for (int r = 0; r < 30; ++r) flats.push_back(std::to_string(r));
  const std::vector<int> groups = GroupsOf(flats, FoldScheme::kLeaveOneRoomOut);
  ThreadPool pool({.num_threads = 2});
  std::vector<std::pair<int, int>> calls;
  auto with = VisionNeighbours::Compute(d, groups, &pool, [&](int done, int total) {
    calls.emplace_back(done, total);
  });
  auto without = VisionNeighbours::Compute(d, groups, nullptr);
  ASSERT_TRUE(with.ok() && without.ok());
  ASSERT_EQ(calls.size(), 2u);
  EXPECT_EQ(calls[0], std::make_pair(1, 2));
  EXPECT_EQ(calls[1], std::make_pair(2, 2));
  for (int i = 0; i < with->num_parts(); ++i)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(with->Best(i, c, -1), without->Best(i, c, -1)) << i << " " << c;
}

TEST(VisionCvTest, RoomDistributionsSumToOne) {
  const VisionData d = RandomVision(8, 3, 3, 4, 5);
  std::vector<std::string> flats;
  for (int r = 0; r < 8; ++r) flats.push_back(std::to_string(r));
  const std::vector<int> groups = GroupsOf(flats, FoldScheme::kLeaveOneRoomOut);
  auto nn = VisionNeighbours::Compute(d, groups, nullptr);
  ASSERT_TRUE(nn.ok());
  auto folds = MakeFolds(groups);
  ASSERT_TRUE(folds.ok());
  auto run = VisionCrossValidate(d, *nn, groups, *folds, nullptr);
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  for (const auto& room : run->rooms) {
    ASSERT_TRUE(room.available);
    EXPECT_NEAR(Sum(room), 1.0, 1e-9);
  }
  for (double t : run->temperature) EXPECT_GT(t, 0);
}

// Vision parts in one tight cluster per category (2 images × 4 parts per
// room, two rooms per flat), except the "poisoned" room 0 (category 0,
// alone in its flat): its parts sit halfway between category 1's cluster
// and an empty corner, nearer to category 1 than to 0 or 2. Held out, it can
// only be called category 0 if its own parts reached the dictionary of its
// fold (distance 0); elsewhere its parts are too far from every other room
// to mislead them, so every other room is recognised.
struct ClusteredVision {
  int k = 3;
  std::vector<std::string> flats;
  VisionData data;

  ClusteredVision() {
    std::mt19937_64 rng(21);
    std::normal_distribution<float> g(0, 0.05f);
    data.num_categories = k;
    const int rooms = 13, images = 2, parts = 4, dim = 4;
    data.parts.resize(rooms * images * parts, dim);
    int row = 0;
    for (int r = 0; r < rooms; ++r) {
      const int c = r == 0 ? 0 : (r - 1) / 2 % k;
      data.room_label.push_back(c);
      flats.push_back(r == 0 ? "poisoned" : "flat" + std::to_string((r - 1) / 2));
      for (int i = 0; i < images; ++i) {
        data.image_room.push_back(r);
        for (int p = 0; p < parts; ++p, ++row) {
          for (int d = 0; d < dim; ++d) {
            const float centre = r == 0 ? (d == 1 || d == 3 ? 0.5f : 0.0f) : (d == c ? 1.0f : 0.0f);
            data.parts(row, d) = centre + g(rng);
          }
          data.part_room.push_back(r);
          data.part_image.push_back(static_cast<int>(data.image_room.size()) - 1);
        }
      }
    }
  }
};

TEST(VisionCvTest, LearnedDictionariesPerFoldNeverSeeTheHeldOutFlat) {
  const ClusteredVision w;
  auto groups = GroupsOf(w.flats, w.data.room_label, *ParseFoldPlan("flat:3"), 5);
  ASSERT_TRUE(groups.ok()) << groups.status().ToString();
  auto folds = MakeFolds(*groups);
  ASSERT_TRUE(folds.ok());
  ASSERT_EQ(folds->size(), 3u);
  ThreadPool pool({.num_threads = 2});
  categorize::TrainerOptions options;
  for (DictionaryMethod method :
       {DictionaryMethod::kAffinityPropagation, DictionaryMethod::kMcabe}) {
    SCOPED_TRACE(categorize::DictionaryMethodName(method));
    int folds_done = 0;
    auto run = VisionDictionaryCrossValidate(w.data, *groups, *folds, method, options, &pool,
                                             [&](int done, int total) {
                                               EXPECT_EQ(total, 3);
                                               folds_done = done;
                                             });
    ASSERT_TRUE(run.ok()) << run.status().ToString();
    EXPECT_EQ(folds_done, 3);
    EXPECT_EQ(run->folds, 3);
    // A learned dictionary: at least one exemplar per category and fold,
    // fewer than all training parts.
    EXPECT_GE(run->exemplars_total, 3 * w.k);
    EXPECT_LT(run->exemplars_total, 2 * w.data.parts.rows());
    ASSERT_EQ(run->exemplars_per_category.size(), static_cast<size_t>(w.k));
    int64_t sum = 0;
    for (int64_t e : run->exemplars_per_category) {
      EXPECT_GE(e, 3);  // at least one per fold
      sum += e;
    }
    EXPECT_EQ(sum, run->exemplars_total);
    for (double t : run->temperature) EXPECT_GT(t, 0);
    for (size_t r = 0; r < run->rooms.size(); ++r) {
      ASSERT_TRUE(run->rooms[r].available) << r;
      EXPECT_NEAR(Sum(run->rooms[r]), 1.0, 1e-9);
      const CategoryId expected = r == 0 ? 1 : w.data.room_label[r];
      EXPECT_EQ(run->rooms[r].Map(), expected) << "room " << r;
    }
  }
  // A fold without a training part of some category is refused by name.
  Fold all_test;
  all_test.group = 0;
  for (int r = 0; r < 13; ++r) (w.data.room_label[r] == 2 ? all_test.test : all_test.train).push_back(r);
  auto refused = VisionDictionaryCrossValidate(w.data, *groups, {all_test},
                                               DictionaryMethod::kMcabe, options, &pool);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("fold 0: category 2 has no training part"),
            std::string::npos)
      << refused.status().message();
}

TEST(FusionEvalTest, WeightZeroIsVisionAndOneIsLaser) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.01, 1);
  const int k = 3, n = 30;
  std::vector<Distribution> laser, vision;
  std::vector<CategoryId> labels;
  std::vector<int> rooms;
  for (int r = 0; r < n; ++r) {
    Distribution l{{u(rng), u(rng), u(rng)}, true},
        v{{u(rng), u(rng), u(rng)}, true};
    for (auto* d : {&l, &v}) {
      const double s = d->p[0] + d->p[1] + d->p[2];
      for (double& p : d->p) p /= s;
    }
    laser.push_back(l);
    vision.push_back(v);
    labels.push_back(r % k);
    rooms.push_back(r);
  }
  auto sweep = SweepWeights(laser, vision, labels, rooms, k, 0.01);
  ASSERT_TRUE(sweep.ok());
  ASSERT_EQ(sweep->size(), 101u);
  auto only = [&](const std::vector<Distribution>& d) {
    return *ComputeMeasures(*Confusion(d, labels, k));
  };
  EXPECT_DOUBLE_EQ(sweep->front().w, 0.0);
  EXPECT_DOUBLE_EQ(sweep->front().measures.msr, only(vision).msr);
  EXPECT_DOUBLE_EQ(sweep->front().measures.acc, only(vision).acc);
  EXPECT_DOUBLE_EQ(sweep->back().w, 1.0);
  EXPECT_DOUBLE_EQ(sweep->back().measures.msr, only(laser).msr);
  EXPECT_DOUBLE_EQ(sweep->back().measures.acc, only(laser).acc);
}

// The evaluation picks w with training's rule (categorize::ChooseFusionWeight):
// the chosen w is a best point of the report's sweep, highest Msr, then Acc,
// then nearest 0.5, on the same grid.
TEST(FusionEvalTest, TheChosenWeightIsTheSweepsBestPoint) {
  for (uint64_t seed : {3u, 4u, 5u, 6u}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.01, 1);
    const int k = 3, n = 12;
    std::vector<Distribution> laser, vision;
    std::vector<CategoryId> labels;
    std::vector<int> rooms;
    for (int r = 0; r < n; ++r) {
      Distribution l{{u(rng), u(rng), u(rng)}, true}, v{{u(rng), u(rng), u(rng)}, true};
      for (auto* d : {&l, &v}) {
        const double s = d->p[0] + d->p[1] + d->p[2];
        for (double& p : d->p) p /= s;
      }
      laser.push_back(l);
      vision.push_back(v);
      labels.push_back(r % k);
      rooms.push_back(r);
    }
    auto sweep = SweepWeights(laser, vision, labels, rooms, k, 0.05);
    auto w = categorize::ChooseFusionWeight(laser, vision, labels, k, 0.05);
    ASSERT_TRUE(sweep.ok() && w.ok()) << "seed " << seed;
    const WeightPoint* chosen = nullptr;
    for (const WeightPoint& p : *sweep) {
      if (p.w == *w) chosen = &p;
    }
    ASSERT_NE(chosen, nullptr) << "seed " << seed << ": w " << *w << " is not on the grid";
    for (const WeightPoint& p : *sweep) {
      const auto key = [](const WeightPoint& q) {
        return std::make_tuple(std::lround(q.measures.msr * 1e6), std::lround(q.measures.acc * 1e6),
                               -std::abs(q.w - 0.5));
      };
      EXPECT_LE(key(p), key(*chosen)) << "seed " << seed << ": w " << p.w << " beats " << *w;
    }
  }
}

TEST(FusionEvalTest, InnerCvWeightIgnoresTheOuterTestRoom) {
  // Laser: 12 rooms, 3 categories. Vision: random parts. Changing the outer
  // test room's own ψ row and parts must not change the w its fold picks.
  PoisonedLaser w;
  VisionData v = RandomVision(w.rooms, 2, 3, w.k, 9);
  v.room_label = w.labels;
  const std::vector<int> groups =
      GroupsOf(w.flats, FoldScheme::kLeaveOneRoomOut);
  auto folds = MakeFolds(groups);
  ASSERT_TRUE(folds.ok());
  auto weights_for = [&](const LaserData& ld, const VisionData& vd) {
    auto nn = VisionNeighbours::Compute(vd, groups, nullptr);
    EXPECT_TRUE(nn.ok());
    auto run = VisionCrossValidate(vd, *nn, groups, *folds, nullptr);
    EXPECT_TRUE(run.ok());
    auto inner = ChooseWeightsByInnerCv(
        ld, vd, *nn, groups, *folds, run->temperature,
        DictionaryMethod::kGreedy, {}, {.step = 0.05}, nullptr);
    EXPECT_TRUE(inner.ok()) << inner.status().ToString();
    return std::make_pair(inner->fold_weight, inner->fold_balance);
  };
  const auto base = weights_for(w.data, v);
  // Poison room 0 (fold 0's test room): ψ row/column and parts.
  std::vector<double> m(w.rooms * w.rooms);
  for (int a = 0; a < w.rooms; ++a) {
    for (int b = 0; b < w.rooms; ++b) {
      const bool twins = a / 2 == b / 2;
      m[a * w.rooms + b] =
          (a == 0 || b == 0) ? (a == b ? 1.0 : 0.9) : (twins ? 1.0 : 0.2);
    }
  }
  auto poisoned =
      std::move(learning::DenseAffinityProvider::Create(w.rooms, m)).value();
  LaserData ld = w.data;
  ld.psi = poisoned.get();
  VisionData vd = v;
  for (int i = 0; i < static_cast<int>(vd.part_room.size()); ++i) {
    if (vd.part_room[i] == 0) vd.parts.row(i).setConstant(100.0f);
  }
  const auto after = weights_for(ld, vd);
  EXPECT_DOUBLE_EQ(base.first[0], after.first[0]);
  ASSERT_EQ(base.second[0].size(), 3u);
  EXPECT_EQ(base.second[0], after.second[0]);
}

TEST(FusionEvalTest, TheFusedRecallBalanceUndoesALaserBiasThatVisionCannotFix) {
  // BiasedLaser's eq. (8) calls every room category 0; vision's parts are
  // all alike, so its votes are flat and the pool keeps the laser's bias.
  // The balance fitted on each fold's inner predictions raises category 1.
  BiasedLaser b;
  VisionData v = RandomVision(b.rooms, 1, 2, 2, 5);
  v.room_label = b.data.room_label;
  v.parts.setZero();
  std::vector<std::string> names;
  for (int r = 0; r < b.rooms; ++r) names.push_back(std::to_string(r));
  const std::vector<int> groups = GroupsOf(names, FoldScheme::kLeaveOneRoomOut);
  auto folds = MakeFolds(groups);
  ASSERT_TRUE(folds.ok());
  auto nn = VisionNeighbours::Compute(v, groups, nullptr);
  ASSERT_TRUE(nn.ok());
  auto vision = VisionCrossValidate(v, *nn, groups, *folds, nullptr);
  ASSERT_TRUE(vision.ok()) << vision.status().ToString();
  auto laser = LaserCrossValidate(b.data, *folds, DictionaryMethod::kGreedy, {}, nullptr);
  ASSERT_TRUE(laser.ok());
  auto inner = ChooseWeightsByInnerCv(b.data, v, *nn, groups, *folds, vision->temperature,
                                      DictionaryMethod::kGreedy, {}, {.step = 0.05}, nullptr);
  ASSERT_TRUE(inner.ok()) << inner.status().ToString();
  auto fused = FuseAll(laser->rooms, vision->rooms, inner->room_weight);
  ASSERT_TRUE(fused.ok());
  for (int r = 0; r < b.rooms; ++r) {
    ASSERT_EQ(inner->room_balance[r].size(), 2u) << r;
    EXPECT_GT(inner->room_balance[r][1], inner->room_balance[r][0]) << r;
    EXPECT_EQ((*fused)[r].Map(), 0) << r;
    auto balanced = categorize::ApplyRecallBalance((*fused)[r], inner->room_balance[r]);
    ASSERT_TRUE(balanced.ok());
    EXPECT_EQ(balanced->Map(), b.data.room_label[r]) << r;
  }
}

}  // namespace
}  // namespace roomcat::eval
