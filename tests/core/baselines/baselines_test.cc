// Behaviour both baselines share (RoomClassifier): they tell two obviously
// different room types apart on held-out rooms, answer a distribution over
// the category set, refuse to predict untrained or to train on one
// category, and survive rooms that saw nothing.

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

#include "core/baselines/hoc_svm.h"
#include "core/baselines/mozos_adaboost.h"
#include "core/baselines/room_classifier.h"
#include "core/common/categories.h"
#include "tests/core/baselines/synthetic_rooms.h"

namespace roomcat::baselines {
namespace {

using testing::CorridorsAndHalls;
using testing::NoReturnRoom;

constexpr int kScansPerRoom = 24;

std::unique_ptr<RoomClassifier> Make(const std::string& name) {
  auto c = MakeBaseline(name);
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  return std::move(*c);
}

class RoomClassifierTest : public ::testing::TestWithParam<std::string> {};

TEST_P(RoomClassifierTest, SeparatesCorridorsFromHallsOnHeldOutRooms) {
  const std::uint64_t seed = 7;
  std::cout << "seed " << seed << "\n";
  std::vector<sensor::RoomSession> train_sessions, test_sessions;
  const auto train = CorridorsAndHalls(6, seed, kScansPerRoom, &train_sessions);
  const auto test =
      CorridorsAndHalls(5, seed + 100, kScansPerRoom, &test_sessions);
  auto classifier = Make(GetParam());
  ThreadPool pool(ThreadPoolOptions{.num_threads = 2});
  ASSERT_TRUE(classifier->Train(train, CategorySet::Default(), &pool).ok());
  int correct = 0;
  for (const auto& room : test) {
    auto p = classifier->Predict(*room.session);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    const CategoryId map = std::max_element(p->begin(), p->end()) - p->begin();
    correct += map == room.category ? 1 : 0;
  }
  // Chance is 5 of 10; these shapes are unmistakable.
  EXPECT_GE(correct, 9) << GetParam() << ": " << correct << " of "
                        << test.size();
}

TEST_P(RoomClassifierTest,
       PredictIsADeterministicDistributionOverTheCategorySet) {
  std::vector<sensor::RoomSession> sessions;
  const auto rooms = CorridorsAndHalls(4, 3, kScansPerRoom, &sessions);
  const CategorySet& cats = CategorySet::Default();
  auto a = Make(GetParam()), b = Make(GetParam());
  ASSERT_TRUE(a->Train(rooms, cats, nullptr).ok());
  ThreadPool pool(ThreadPoolOptions{.num_threads = 2});
  ASSERT_TRUE(b->Train(rooms, cats, &pool).ok());
  const auto probe =
      testing::SimulatedRoom(testing::RoomShape::kHall, 999, kScansPerRoom);
  auto p1 = a->Predict(probe), p2 = a->Predict(probe), p3 = b->Predict(probe);
  ASSERT_TRUE(p1.ok() && p2.ok() && p3.ok());
  ASSERT_EQ(p1->size(), static_cast<std::size_t>(cats.size()));
  EXPECT_NEAR(std::accumulate(p1->begin(), p1->end(), 0.0), 1.0, 1e-9);
  EXPECT_EQ(*p1, *p2);
  EXPECT_EQ(*p1, *p3);  // threads do not change the model
  for (CategoryId c = 0; c < cats.size(); ++c) {
    if (c != *cats.Find("CO") && c != *cats.Find("LR")) {
      EXPECT_EQ((*p1)[c], 0.0) << "untrained category " << cats.abbrev(c);
    }
  }
}

TEST_P(RoomClassifierTest, PredictBeforeTrainIsFailedPrecondition) {
  auto c = Make(GetParam());
  EXPECT_EQ(c->Name(), GetParam());
  auto p = c->Predict(testing::SimulatedRoom(testing::RoomShape::kHall, 1, 3));
  EXPECT_EQ(p.status().code(), StatusCode::kFailedPrecondition);
}

TEST_P(RoomClassifierTest, TrainRefusesEmptyOneCategoryAndBadLabels) {
  auto c = Make(GetParam());
  const CategorySet& cats = CategorySet::Default();
  Status s = c->Train({}, cats, nullptr);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("no training rooms"), std::string::npos)
      << s.message();

  std::vector<sensor::RoomSession> sessions;
  auto rooms = CorridorsAndHalls(2, 5, 6, &sessions);
  std::vector<categorize::TrainingRoom> halls;
  for (const auto& r : rooms) {
    if (r.category == *cats.Find("LR")) halls.push_back(r);
  }
  s = c->Train(halls, cats, nullptr);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("at least two"), std::string::npos) << s.message();

  auto bad = rooms;
  bad[0].category = 17;
  s = c->Train(bad, cats, nullptr);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("category id 17"), std::string::npos)
      << s.message();
  bad = rooms;
  bad[1].session = nullptr;
  EXPECT_EQ(c->Train(bad, cats, nullptr).code(), StatusCode::kInvalidArgument);
  // Still untrained after the failures.
  EXPECT_EQ(c->Predict(sessions[0]).status().code(),
            StatusCode::kFailedPrecondition);
}

TEST_P(RoomClassifierTest,
       RoomsThatSawNothingAreSkippedInTrainingAndUniformInPredict) {
  const CategorySet& cats = CategorySet::Default();
  std::vector<sensor::RoomSession> sessions;
  auto rooms = CorridorsAndHalls(4, 11, kScansPerRoom, &sessions);
  const sensor::RoomSession blind = NoReturnRoom(10);
  rooms.push_back({&blind, *cats.Find("BA")});
  auto c = Make(GetParam());
  ASSERT_TRUE(c->Train(rooms, cats, nullptr).ok());
  auto p = c->Predict(blind);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  for (double v : *p) EXPECT_DOUBLE_EQ(v, 1.0 / cats.size());
  auto empty = c->Predict(sensor::RoomSession{});
  ASSERT_TRUE(empty.ok());
  EXPECT_DOUBLE_EQ((*empty)[0], 1.0 / cats.size());
}

TEST_P(RoomClassifierTest,
       OneCategoryLeftAfterSkippingBlindRoomsIsFailedPrecondition) {
  const CategorySet& cats = CategorySet::Default();
  const sensor::RoomSession hall =
      testing::SimulatedRoom(testing::RoomShape::kHall, 2, 10);
  const sensor::RoomSession blind = NoReturnRoom(10);
  auto c = Make(GetParam());
  const Status s = c->Train(
      {{&hall, *cats.Find("LR")}, {&blind, *cats.Find("CO")}}, cats, nullptr);
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << s.ToString();
}

TEST_P(RoomClassifierTest, MalformedScanInPredictIsInvalidArgument) {
  std::vector<sensor::RoomSession> sessions;
  const auto rooms = CorridorsAndHalls(3, 13, 12, &sessions);
  auto c = Make(GetParam());
  ASSERT_TRUE(c->Train(rooms, CategorySet::Default(), nullptr).ok());
  sensor::RoomSession broken = sessions[0];
  broken.scans[0].range_max = -1.0f;
  EXPECT_EQ(c->Predict(broken).status().code(), StatusCode::kInvalidArgument);
}

INSTANTIATE_TEST_SUITE_P(Baselines, RoomClassifierTest,
                         ::testing::Values("mozos-adaboost", "hoc-svm"),
                         [](const auto& info) {
                           return info.param == "mozos-adaboost"
                                      ? std::string("Mozos")
                                      : std::string("Hoc");
                         });

TEST(MakeBaselineTest, UnknownNameIsInvalidArgumentListingTheKnownOnes) {
  auto c = MakeBaseline("svm-rbf");
  ASSERT_EQ(c.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("svm-rbf"), std::string::npos);
  EXPECT_NE(c.status().message().find("mozos-adaboost"), std::string::npos);
  EXPECT_NE(c.status().message().find("hoc-svm"), std::string::npos);
}

TEST(MakeBaselineTest, BadOptionsAreInvalidArgumentNamingTheField) {
  MozosOptions m;
  m.boost_type = "ada";
  auto a = MakeMozosAdaBoost(m);
  ASSERT_EQ(a.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("boost_type"), std::string::npos);
  m = {};
  m.vote = "plurality";
  EXPECT_NE(MakeMozosAdaBoost(m).status().message().find("vote"),
            std::string::npos);
  HocOptions h;
  h.c_step = 1.0;
  auto b = MakeHocSvm(h);
  ASSERT_EQ(b.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(b.status().message().find("c_step"), std::string::npos);
  h = {};
  h.grid.cells_per_side = 0;
  EXPECT_NE(MakeHocSvm(h).status().message().find("cells_per_side"),
            std::string::npos);
}

TEST(HocSvmTest, VocabularyComesFromTrainingRoomsOnly) {
  // Two training sets that differ only in their rooms give different
  // vocabularies; the held-out room never changes what was learned.
  std::vector<sensor::RoomSession> s1, s2;
  const auto r1 = CorridorsAndHalls(3, 21, 12, &s1);
  const auto r2 = CorridorsAndHalls(3, 22, 12, &s2);
  auto a = MakeHocSvm({}), b = MakeHocSvm({});
  ASSERT_TRUE(a.ok() && b.ok());
  auto* ha = static_cast<HocSvm*>(a->get());
  auto* hb = static_cast<HocSvm*>(b->get());
  ASSERT_TRUE(ha->Train(r1, CategorySet::Default(), nullptr).ok());
  ASSERT_TRUE(hb->Train(r1, CategorySet::Default(), nullptr).ok());
  const auto before = ha->Describe(s2[0]);
  ASSERT_TRUE(before.ok());
  // Predicting another room leaves the model as it was.
  ASSERT_TRUE(ha->Predict(s2[1]).ok());
  EXPECT_EQ(*ha->Describe(s2[0]), *before);
  EXPECT_EQ(*hb->Describe(s2[0]), *before);
  ASSERT_TRUE(hb->Train(r2, CategorySet::Default(), nullptr).ok());
  EXPECT_NE(*hb->Describe(s2[0]), *before);
}

TEST(MozosAdaBoostTest, TrainsWhenOneRoomMakesACategoryEasyToSeparate) {
  // One hall beside two corridors, 40 scans each (seed 8, found by a
  // sweep): with OpenCV's weight trimming the hall's one-vs-rest problem
  // asserts (fabs(sumw) > 0); it is trained again without trimming and
  // still tells a held-out hall from a corridor.
  std::vector<sensor::RoomSession> sessions;
  auto rooms = CorridorsAndHalls(2, 8, 40, &sessions);
  const CategoryId hall = rooms.back().category;
  std::vector<categorize::TrainingRoom> one_hall;
  bool kept = false;
  for (const auto& r : rooms) {
    if (r.category != hall || !kept) one_hall.push_back(r);
    if (r.category == hall) kept = true;
  }
  ASSERT_EQ(one_hall.size(), 3u);
  auto clf = MakeMozosAdaBoost({});
  ASSERT_TRUE(clf.ok());
  const Status s = (*clf)->Train(one_hall, CategorySet::Default(), nullptr);
  ASSERT_TRUE(s.ok()) << s.ToString();
  // The retry is what this exercises: if OpenCV stops asserting here, this
  // says so rather than passing without reaching it. Both one-vs-rest
  // problems are retried: with two categories they are one split.
  EXPECT_EQ(static_cast<MozosAdaBoost*>(clf->get())->untrimmed_retries(), 2);
  std::vector<sensor::RoomSession> held_out;
  const auto test = CorridorsAndHalls(1, 77, 40, &held_out);
  for (const auto& r : test) {
    auto p = (*clf)->Predict(*r.session);
    ASSERT_TRUE(p.ok()) << p.status().ToString();
    EXPECT_EQ(std::max_element(p->begin(), p->end()) - p->begin(), r.category);
  }
}

}  // namespace
}  // namespace roomcat::baselines
