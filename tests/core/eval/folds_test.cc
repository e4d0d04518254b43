#include "core/eval/folds.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

namespace roomcat::eval {
namespace {

const std::vector<std::string> kFlats = {"a", "a", "b", "c", "c", "c", ""};

TEST(FoldsTest, LeaveOneRoomOutTestsEveryRoomOnceAndNeverTrainsOnIt) {
  auto folds = MakeFolds(GroupsOf(kFlats, FoldScheme::kLeaveOneRoomOut));
  ASSERT_TRUE(folds.ok());
  ASSERT_EQ(folds->size(), kFlats.size());
  std::multiset<int> tested;
  for (const Fold& f : *folds) {
    ASSERT_EQ(f.test.size(), 1u);
    tested.insert(f.test[0]);
    EXPECT_EQ(f.train.size(), kFlats.size() - 1);
    for (int r : f.train) EXPECT_NE(r, f.test[0]);
  }
  EXPECT_EQ(tested.size(), kFlats.size());
  EXPECT_EQ(std::set<int>(tested.begin(), tested.end()).size(), kFlats.size());
}

TEST(FoldsTest, LeaveOneFlatOutKeepsAFlatOnOneSide) {
  const std::vector<int> groups =
      GroupsOf(kFlats, FoldScheme::kLeaveOneFlatOut);
  auto folds = MakeFolds(groups);
  ASSERT_TRUE(folds.ok());
  ASSERT_EQ(folds->size(), 4u);  // a, b, c and the flat-less room
  for (const Fold& f : *folds) {
    for (int t : f.test) {
      for (int r : f.train)
        EXPECT_TRUE(kFlats[t].empty() || kFlats[r] != kFlats[t]);
    }
  }
  EXPECT_EQ((*folds)[2].test, (std::vector<int>{3, 4, 5}));
}

TEST(FoldsTest, InnerFoldsCoverOnlyTheTrainingRooms) {
  const std::vector<int> groups =
      GroupsOf(kFlats, FoldScheme::kLeaveOneFlatOut);
  const std::vector<Fold> inner = InnerFolds({0, 1, 3, 4, 5}, groups);
  ASSERT_EQ(inner.size(), 2u);
  for (const Fold& f : inner) {
    for (int r : f.train) EXPECT_TRUE(r != 2 && r != 6);
    for (int r : f.test) EXPECT_TRUE(r != 2 && r != 6);
  }
}

TEST(FoldsTest, RefusesASingleGroup) {
  EXPECT_FALSE(
      MakeFolds(GroupsOf({"x", "x"}, FoldScheme::kLeaveOneFlatOut)).ok());
  EXPECT_FALSE(ParseFoldScheme("rooms").ok());
  EXPECT_EQ(*ParseFoldScheme("flat"), FoldScheme::kLeaveOneFlatOut);
}

TEST(FoldsTest, ParsesKFoldPlansAndRefusesBadCountsByName) {
  auto plan = ParseFoldPlan("flat:10");
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  EXPECT_EQ(plan->scheme, FoldScheme::kLeaveOneFlatOut);
  EXPECT_EQ(plan->k, 10);
  EXPECT_EQ(plan->Describe(3), "10 folds by flat (fold seed 3)");
  EXPECT_EQ(ParseFoldPlan("room")->k, 0);
  EXPECT_EQ(ParseFoldPlan("room")->Describe(1), "leave-one-room-out");
  for (const char* bad : {"flat:1", "flat:0", "flat:-2", "flat:", "flat:x", "flat:3x", "flats:3"}) {
    auto p = ParseFoldPlan(bad);
    ASSERT_FALSE(p.ok()) << bad;
    EXPECT_NE(p.status().message().find(bad), std::string::npos) << p.status().message();
  }
}

TEST(FoldsTest, KFoldsKeepUnitsWholeBalanceSizesAndSpreadEachCategory) {
  // 40 flats of 1-3 rooms; category 5 is rare (4 rooms).
  std::vector<std::string> flats;
  std::vector<int> labels;
  for (int f = 0; f < 40; ++f) {
    for (int r = 0; r <= f % 3; ++r) {
      flats.push_back("f" + std::to_string(f));
      labels.push_back(f < 4 && r == 0 ? 5 : (f + r) % 5);
    }
  }
  for (FoldScheme scheme : {FoldScheme::kLeaveOneRoomOut, FoldScheme::kLeaveOneFlatOut}) {
    SCOPED_TRACE(FoldSchemeName(scheme));
    FoldPlan plan{scheme, 4};
    auto groups = GroupsOf(flats, labels, plan, 7);
    ASSERT_TRUE(groups.ok()) << groups.status().ToString();
    std::vector<int> units = GroupsOf(flats, scheme);
    std::map<int, std::set<int>> folds_of_unit;
    std::map<int, std::set<int>> units_of_fold;
    std::map<int, std::vector<int>> rare_in_fold;
    for (size_t r = 0; r < flats.size(); ++r) {
      ASSERT_GE((*groups)[r], 0);
      ASSERT_LT((*groups)[r], 4);
      folds_of_unit[units[r]].insert((*groups)[r]);
      units_of_fold[(*groups)[r]].insert(units[r]);
      if (labels[r] == 5) rare_in_fold[(*groups)[r]].push_back(static_cast<int>(r));
    }
    for (const auto& [u, f] : folds_of_unit) EXPECT_EQ(f.size(), 1u) << "unit " << u;
    const size_t n_units = folds_of_unit.size();
    for (const auto& [f, u] : units_of_fold) {
      EXPECT_GE(u.size(), n_units / 4) << "fold " << f;
      EXPECT_LE(u.size(), (n_units + 3) / 4) << "fold " << f;
    }
    EXPECT_EQ(rare_in_fold.size(), 4u);  // the 4 rare rooms in 4 different folds
    // The same seed deals the same folds; another seed another deal.
    EXPECT_EQ(*GroupsOf(flats, labels, plan, 7), *groups);
    EXPECT_NE(*GroupsOf(flats, labels, plan, 8), *groups);
  }
  auto too_many = GroupsOf(flats, labels, FoldPlan{FoldScheme::kLeaveOneFlatOut, 41}, 1);
  ASSERT_FALSE(too_many.ok());
  EXPECT_NE(too_many.status().message().find("41 folds by flat need at least 41 flats, the "
                                             "dataset has 40"),
            std::string::npos)
      << too_many.status().message();
  EXPECT_FALSE(GroupsOf(flats, {1, 2}, FoldPlan{FoldScheme::kLeaveOneFlatOut, 2}, 1).ok());
  // k = 0 is the one-fold-per-unit scheme itself.
  EXPECT_EQ(*GroupsOf(flats, labels, FoldPlan{FoldScheme::kLeaveOneFlatOut, 0}, 1),
            GroupsOf(flats, FoldScheme::kLeaveOneFlatOut));
}

TEST(FoldsTest, EachOuterFoldGetsItsInnerFoldsAtMostTheCapAndTheFirstErrorNamesIt) {
  const std::vector<int> groups = {0, 1, 2, 3, 4, 5, 6, 7};
  auto folds = MakeFolds(groups);
  ASSERT_TRUE(folds.ok());
  ThreadPool pool({.num_threads = 2});
  std::vector<int> seen(folds->size(), -1);
  int last_done = 0;
  auto run = ForEachOuterFold(
      *folds, groups, 3, 1, &pool,
      [&](size_t f, const Fold& outer, const std::vector<Fold>& inner) -> Status {
        seen[f] = static_cast<int>(inner.size());
        for (const Fold& in : inner) {
          for (int r : in.test) {
            if (r == outer.test[0]) return InternalError("the outer test room is in an inner fold");
          }
        }
        return Status::Ok();
      },
      [&](int done, int total) {
        EXPECT_EQ(total, 8);
        last_done = done;
      });
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_EQ(*run, 8 * 3);
  EXPECT_EQ(last_done, 8);
  for (int n : seen) EXPECT_EQ(n, 3);
  auto all = ForEachOuterFold(*folds, groups, 0, 1, nullptr,
                              [](size_t, const Fold&, const std::vector<Fold>&) { return Status::Ok(); });
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(*all, 8 * 7);  // every inner fold of seven training rooms
  auto failed = ForEachOuterFold(*folds, groups, 0, 1, &pool,
                                 [](size_t f, const Fold&, const std::vector<Fold>&) {
                                   return f == 5 ? InvalidArgumentError("bad fold") : Status::Ok();
                                 });
  ASSERT_FALSE(failed.ok());
  EXPECT_NE(failed.status().message().find("outer fold 5"), std::string::npos)
      << failed.status().message();
  EXPECT_FALSE(ForEachOuterFold(*folds, groups, -1, 1, nullptr,
                                [](size_t, const Fold&, const std::vector<Fold>&) {
                                  return Status::Ok();
                                }).ok());
}

}  // namespace
}  // namespace roomcat::eval
