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

}  // namespace
}  // namespace roomcat::eval
