#include "core/eval/folds.h"

#include <gtest/gtest.h>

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
