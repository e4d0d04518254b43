// The laser separability diagnostics: mean similarity between categories and
// cross-validated 1-nearest neighbour, on hand-made similarity matrices.

#include "core/eval/separability.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "core/categorize/shape_model.h"
#include "core/eval/folds.h"

namespace roomcat::eval {
namespace {

// Rooms 0..3, labels {0, 0, 1, 1}; room r has graphs listed in `graph_room`.
GraphSimilarity FourRooms(std::vector<int> graph_room, std::vector<double> similarity) {
  GraphSimilarity d;
  d.num_categories = 2;
  d.room_label = {0, 0, 1, 1};
  d.graph_room = std::move(graph_room);
  d.similarity = std::move(similarity);
  return d;
}

TEST(SeparabilityTest, MeanSimilarityLeavesOutPairsOfTheSameGroup) {
  // One graph per room. Same-category pairs 0.8 (rooms 0-1) and 0.6 (2-3),
  // cross-category 0.1 except 0-2 = 0.3; the diagonal (9) must not count.
  const auto d = FourRooms({0, 1, 2, 3}, {
                                             9, .8, .3, .1,  //
                                             .8, 9, .1, .1,  //
                                             .3, .1, 9, .6,  //
                                             .1, .1, .6, 9,
                                         });
  auto by_room = MeanCategorySimilarity(d, GroupsOf({"a", "b", "c", "d"}, FoldScheme::kLeaveOneRoomOut));
  ASSERT_TRUE(by_room.ok()) << by_room.status().ToString();
  EXPECT_DOUBLE_EQ((*by_room)[0], 0.8);
  EXPECT_DOUBLE_EQ((*by_room)[1], (0.3 + 0.1 + 0.1 + 0.1) / 4);
  EXPECT_DOUBLE_EQ((*by_room)[2], (*by_room)[1]);
  EXPECT_DOUBLE_EQ((*by_room)[3], 0.6);
  // Rooms 0 and 1 in one flat, 2 and 3 in another: no within-category pair
  // is left, so those cells are NaN; the cross cells keep every pair.
  auto by_flat = MeanCategorySimilarity(d, GroupsOf({"x", "x", "y", "y"}, FoldScheme::kLeaveOneFlatOut));
  ASSERT_TRUE(by_flat.ok());
  EXPECT_TRUE(std::isnan((*by_flat)[0]));
  EXPECT_TRUE(std::isnan((*by_flat)[3]));
  EXPECT_DOUBLE_EQ((*by_flat)[1], (*by_room)[1]);
}

TEST(SeparabilityTest, NearestNeighbourNeverUsesTheTestRoomsOwnGraphs) {
  // Room 0 has two graphs (0, 1) that are each other's best match (0.9); the
  // best match outside room 0 is graph 3 (room 2, label 1) at 0.5, then graph
  // 2 (room 1, label 0) at 0.4. Leaking room 0 into its own fold would answer
  // label 0 with certainty; the honest answer is label 1.
  const auto d = FourRooms({0, 0, 1, 2, 3}, {
                                                1, .9, .4, .5, .0,  //
                                                .9, 1, .4, .5, .0,  //
                                                .4, .4, 1, .2, .2,  //
                                                .5, .5, .2, 1, .7,  //
                                                .0, .0, .2, .7, 1,
                                            });
  auto folds = MakeFolds(GroupsOf({"a", "b", "c", "d"}, FoldScheme::kLeaveOneRoomOut));
  ASSERT_TRUE(folds.ok());
  auto rooms = NearestNeighbourCrossValidate(d, *folds);
  ASSERT_TRUE(rooms.ok()) << rooms.status().ToString();
  ASSERT_EQ(rooms->size(), 4u);
  ASSERT_TRUE((*rooms)[0].available);
  EXPECT_DOUBLE_EQ((*rooms)[0].p[1], 1.0);
  EXPECT_EQ((*rooms)[0].Map(), 1);
  // Room 1's only graph (2): best outside is 0.4 to graphs 0 and 1 (room 0, label 0).
  EXPECT_EQ((*rooms)[1].Map(), 0);
  EXPECT_EQ((*rooms)[2].Map(), 1);  // graph 3 → graph 4 (0.7, label 1)
  EXPECT_EQ((*rooms)[3].Map(), 1);  // graph 4 → graph 3

  // Leave-one-flat-out with rooms 2 and 3 in one flat: room 2 may no longer
  // use room 3, so graph 3 goes to graphs 0/1 (0.5, label 0).
  auto flat_folds = MakeFolds(GroupsOf({"a", "b", "y", "y"}, FoldScheme::kLeaveOneFlatOut));
  ASSERT_TRUE(flat_folds.ok());
  auto by_flat = NearestNeighbourCrossValidate(d, *flat_folds);
  ASSERT_TRUE(by_flat.ok());
  EXPECT_EQ((*by_flat)[2].Map(), 0);
}

TEST(SeparabilityTest, TiesSplitTheVoteAndARoomWithoutGraphsHasNoAnswer) {
  // Graph 0 (room 0) is equally close (0.5) to graph 1 (room 2, label 1) and
  // graph 2 (room 1, label 0); room 3 has no graph.
  const auto d = FourRooms({0, 2, 1}, {
                                          1, .5, .5,  //
                                          .5, 1, .1,  //
                                          .5, .1, 1,
                                      });
  auto folds = MakeFolds(GroupsOf({"a", "b", "c", "d"}, FoldScheme::kLeaveOneRoomOut));
  ASSERT_TRUE(folds.ok());
  auto rooms = NearestNeighbourCrossValidate(d, *folds);
  ASSERT_TRUE(rooms.ok()) << rooms.status().ToString();
  ASSERT_TRUE((*rooms)[0].available);
  EXPECT_DOUBLE_EQ((*rooms)[0].p[0], 0.5);
  EXPECT_DOUBLE_EQ((*rooms)[0].p[1], 0.5);
  EXPECT_FALSE((*rooms)[3].available);
}

TEST(SeparabilityTest, BadInputIsRefusedWithWhatWasWrong) {
  auto folds = MakeFolds(GroupsOf({"a", "b", "c", "d"}, FoldScheme::kLeaveOneRoomOut));
  ASSERT_TRUE(folds.ok());
  const auto groups = GroupsOf({"a", "b", "c", "d"}, FoldScheme::kLeaveOneRoomOut);

  auto wrong_size = FourRooms({0, 1}, {1, 0, 0});
  auto r = NearestNeighbourCrossValidate(wrong_size, *folds);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("3 entries, expected 2×2"), std::string::npos)
      << r.status().message();

  auto not_finite = FourRooms({0, 1}, {1, NAN, 0, 1});
  auto m = MeanCategorySimilarity(not_finite, groups);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("graphs 0 and 1 is not finite"), std::string::npos)
      << m.status().message();

  auto bad_room = FourRooms({0, 7}, {1, 0, 0, 1});
  EXPECT_NE(MeanCategorySimilarity(bad_room, groups).status().message().find("graph 1 belongs to room 7"),
            std::string::npos);

  auto bad_label = FourRooms({0, 1}, {1, 0, 0, 1});
  bad_label.room_label[2] = 5;
  EXPECT_NE(NearestNeighbourCrossValidate(bad_label, *folds).status().message().find("room 2 has label 5"),
            std::string::npos);

  EXPECT_FALSE(MeanCategorySimilarity(FourRooms({0, 1}, {1, 0, 0, 1}), {0, 1}).ok());

  std::vector<Fold> leaky = {{.group = 0, .train = {0, 1}, .test = {1}}};
  auto leak = NearestNeighbourCrossValidate(FourRooms({0, 1}, {1, 0, 0, 1}), leaky);
  ASSERT_FALSE(leak.ok());
  EXPECT_NE(leak.status().message().find("which it also trains on"), std::string::npos);
}

TEST(SeparabilityTest, ShapeAloneNeverFitsTheTestRoomsOwnShape) {
  // Room 0 is the only room of category 2, with a shape (6 m × 0.3 m) far
  // from category 0's (around 1 m) and category 1's (around 3 m). Honestly
  // its fold has no category-2 shape, so P(2) = 0; a fold that fitted room
  // 0's own shape would answer 2 with near certainty.
  const std::vector<lmvg::Shape> shape = {{6.0, 0.3}, {1.0, 1.0}, {1.1, 0.9}, {0.9, 1.1},
                                          {3.0, 3.0}, {3.2, 2.8}, {2.8, 3.2}};
  const std::vector<int> graph_room = {0, 1, 2, 3, 4, 5, 6};
  const std::vector<CategoryId> label = {2, 0, 0, 0, 1, 1, 1};
  auto folds = MakeFolds({0, 1, 2, 3, 4, 5, 6});
  ASSERT_TRUE(folds.ok());
  auto run = ShapeOnlyCrossValidate(shape, graph_room, label, 3, *folds);
  ASSERT_TRUE(run.ok()) << run.status().ToString();
  EXPECT_EQ((*run)[0].p[2], 0.0);
  EXPECT_EQ((*run)[1].Map(), 0);
  EXPECT_EQ((*run)[4].Map(), 1);
  for (const auto& d : *run) EXPECT_NEAR(d.p[0] + d.p[1] + d.p[2], 1.0, 1e-9);
  // The check can fail: a model fitted with room 0's own shape answers 2.
  auto leaky = categorize::ShapeModel::Fit(shape, label, 3);
  ASSERT_TRUE(leaky.ok());
  auto ll = leaky->LogLikelihood(shape[0]);
  ASSERT_TRUE(ll.ok());
  EXPECT_GT((*ll)[2], std::max((*ll)[0], (*ll)[1]) + 5);
  auto bad = ShapeOnlyCrossValidate({{1, 1}}, graph_room, label, 3, *folds);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("1 shapes for 7 graphs"), std::string::npos);
}

}  // namespace
}  // namespace roomcat::eval
