#include "core/laser/pipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/lmvg/builder.h"
#include "tests/core/laser/scan_fixtures.h"

namespace roomcat::laser {
namespace {

const Vocabulary& Vocab() {
  static const Vocabulary* v = [] {
    const auto scans = testing::TrainingScans(30, /*seed=*/21);
    std::vector<ScanView> views;
    for (const auto& s : scans) views.push_back(s.view());
    return new Vocabulary(Vocabulary::LearnFromScans(views).value());
  }();
  return *v;
}

sensor::RoomSession Session(int scans, std::uint32_t seed) {
  const auto room = testing::FurnishedRoom(4.5, 3.5);
  const auto truth = testing::LoopPath({2.25, 1.75}, 0.9, 0.7, scans);
  return testing::SimulateTour(room, truth, testing::NoisyHokuyo(), 0.03, 0.03,
                               seed);
}

TEST(PipelineTest, SessionBecomesOneLmvgPerShortTour) {
  const auto session = Session(130, 3);
  PipelineOptions o;
  o.local_map.scans_per_map = 60;  // two full tours and a short tail of 10
  auto tours = BuildSessionLmvgs(session, Vocab(), o);
  ASSERT_TRUE(tours.ok()) << tours.status().ToString();
  ASSERT_EQ(tours->size(), 2u);  // the 10-scan tail is below min_tour_scans
  for (const TourLmvg& t : *tours) {
    EXPECT_EQ(t.scans, 60);
    ASSERT_GT(t.map.parts.size(), 30u);
    EXPECT_EQ(
        t.graph.size(),
        lmvg::KeptNodeCount(static_cast<int>(t.map.parts.size()), o.lmvg));
    int visible = 0;
    for (int i = 0; i < t.graph.size(); ++i) {
      for (int j = i + 1; j < t.graph.size(); ++j)
        visible += t.graph.Visible(i, j);
    }
    // A furnished room: many, but not all, pairs see each other.
    const int pairs = t.graph.size() * (t.graph.size() - 1) / 2;
    EXPECT_GT(visible, pairs / 5);
    EXPECT_LT(visible, pairs);
  }
  EXPECT_EQ((*tours)[1].first_scan, 60);
}

TEST(PipelineTest, OdometryIsInterpolatedAtScanStamps) {
  sensor::RoomSession s;
  s.scans.resize(3);
  s.scans[0].stamp = 0.5;
  s.scans[1].stamp = 1.5;
  s.scans[2].stamp = 9.0;
  s.odometry.push_back({0.0, {0.0, 0.0, 3.0}, {}});
  s.odometry.push_back({1.0, {1.0, 2.0, -3.0}, {}});  // yaw wraps through π
  s.odometry.push_back({2.0, {3.0, 2.0, -3.0}, {}});
  const auto p = OdometryAtScans(s);
  EXPECT_NEAR(p[0].x, 0.5, 1e-9);
  EXPECT_NEAR(p[0].y, 1.0, 1e-9);
  EXPECT_NEAR(std::abs(p[0].yaw), 3.14159,
              1e-3);  // halfway the short way round
  EXPECT_NEAR(p[1].x, 2.0, 1e-9);
  EXPECT_NEAR(p[2].x, 3.0, 1e-9);  // clamped after the last record
}

TEST(PipelineTest, MalformedScanIsRejectedWithItsIndex) {
  auto session = Session(30, 4);
  session.scans[7].ranges.pop_back();
  auto tours = BuildSessionLmvgs(session, Vocab());
  ASSERT_FALSE(tours.ok());
  EXPECT_EQ(tours.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(tours.status().message().find("scan 7"), std::string::npos)
      << tours.status().ToString();
  EXPECT_EQ(BuildSessionLmvgs(session, Vocabulary()).status().code(),
            StatusCode::kFailedPrecondition);
}

// Seeded random lost beams (NaN) at `rate`.
sensor::RoomSession WithDropouts(sensor::RoomSession s, double rate,
                                 std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& scan : s.scans) {
    for (float& r : scan.ranges) {
      if (u(rng) < rate) r = std::nanf("");
    }
  }
  return s;
}

// Issue 25 / docs/spec.md §4.1: 20 % random dropouts leave the LMVGs within
// 15 % of the clean ones in node count.
TEST(PipelineTest, TwentyPercentDropoutsKeepLmvgSizeWithinFifteenPercent) {
  for (std::uint32_t seed : {5u, 6u}) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed);
    const auto clean = Session(120, seed);
    PipelineOptions o;
    o.local_map.scans_per_map = 60;
    auto a = BuildSessionLmvgs(clean, Vocab(), o);
    auto b = BuildSessionLmvgs(WithDropouts(clean, 0.2, seed), Vocab(), o);
    ASSERT_TRUE(a.ok() && b.ok());
    ASSERT_EQ(a->size(), 2u);
    ASSERT_EQ(b->size(), a->size());
    for (std::size_t t = 0; t < a->size(); ++t) {
      const double na = (*a)[t].graph.size(), nb = (*b)[t].graph.size();
      std::printf("seed %u tour %zu: %g nodes clean, %g at 20 %% dropouts\n", seed, t, na, nb);
      EXPECT_GT(na, 10);
      EXPECT_NEAR(nb, na, 0.15 * na) << "tour " << t;
    }
  }
}

TEST(PipelineTest, EveryInvalidValueIsANoReturnAndATourOfThemSaysWhy) {
  const auto clean = Session(60, 7);
  PipelineOptions o;
  o.local_map.scans_per_map = 60;
  auto a = BuildSessionLmvgs(clean, Vocab(), o);
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), 1u);
  for (float v : {std::numeric_limits<float>::infinity(), std::nanf(""), -1.0f, 1e6f}) {
    SCOPED_TRACE(::testing::Message() << "every 7th range " << v);
    auto holed = clean;
    for (auto& scan : holed.scans) {
      for (std::size_t i = 0; i < scan.ranges.size(); i += 7) scan.ranges[i] = v;
    }
    auto b = BuildSessionLmvgs(holed, Vocab(), o);
    ASSERT_TRUE(b.ok()) << b.status().ToString();
    ASSERT_EQ(b->size(), 1u);
    EXPECT_NEAR((*b)[0].graph.size(), (*a)[0].graph.size(), 0.15 * (*a)[0].graph.size());
  }
  // A blinded laser: accepted, no LMVG, and the reason.
  auto blind = clean;
  for (auto& scan : blind.scans) {
    for (float& r : scan.ranges) r = std::numeric_limits<float>::infinity();
  }
  std::vector<std::string> misses;
  auto c = BuildSessionLmvgs(blind, Vocab(), o, &misses);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_TRUE(c->empty());
  ASSERT_EQ(misses.size(), 1u);
  EXPECT_EQ(misses[0].rfind("tour @0 (60 scans): too few valid ranges (0.0 %", 0), 0u)
      << misses[0];
  // Too short a session, and none at all.
  misses.clear();
  sensor::RoomSession few = blind;  // three scans of nothing
  few.scans.resize(3);
  ASSERT_TRUE(BuildSessionLmvgs(few, Vocab(), o, &misses).ok());
  ASSERT_EQ(misses.size(), 1u);
  EXPECT_NE(misses[0].find("too few scans (3 < 20)"), std::string::npos) << misses[0];
  misses.clear();
  few.scans.clear();
  ASSERT_TRUE(BuildSessionLmvgs(few, Vocab(), o, &misses).ok());
  EXPECT_EQ(misses, std::vector<std::string>{"no scans"});
}

}  // namespace
}  // namespace roomcat::laser

namespace roomcat::laser {
namespace {

// docs/spec.md §5.1: one tour cutter for the streaming session, Categorize
// and the evaluation.
std::vector<TourRange> Cut(const std::vector<double>& stamps, int tour, int min_tour) {
  PipelineOptions o;
  o.local_map.scans_per_map = tour;
  o.min_tour_scans = min_tour;
  TourCutter cutter(o);
  std::vector<TourRange> out;
  for (double t : stamps) {
    for (const TourRange& r : cutter.Add(t)) out.push_back(r);
  }
  for (const TourRange& r : cutter.Finish()) out.push_back(r);
  return out;
}

std::vector<double> Path(double start, int scans) {
  std::vector<double> s;
  for (int i = 0; i < scans; ++i) s.push_back(start + 0.1 * i);
  return s;
}

std::string Show(const std::vector<TourRange>& tours) {
  std::string out;
  for (const TourRange& t : tours) out += std::to_string(t.first) + "+" + std::to_string(t.count) + " ";
  return out;
}

TEST(TourCutterTest, ToursEndAfterNScansOrWhereThePathEnds) {
  // One path of 25 scans, tours of 10: two full tours, the trailing 5 kept
  // (>= min 5).
  EXPECT_EQ(Show(Cut(Path(0, 25), 10, 5)), "0+10 10+10 20+5 ");
  // A trailing piece shorter than min is dropped...
  EXPECT_EQ(Show(Cut(Path(0, 23), 10, 5)), "0+10 10+10 ");
  // ...but a session shorter than a tour still gives its one tour.
  EXPECT_EQ(Show(Cut(Path(0, 3), 10, 5)), "0+3 ");
  // Two paths (a 10 s gap, as dataset rooms have between tours): no tour
  // straddles them, whatever N is.
  std::vector<double> two = Path(0, 12);
  for (double t : Path(20, 12)) two.push_back(t);
  EXPECT_EQ(Show(Cut(two, 10, 2)), "0+10 10+2 12+10 22+2 ");
  EXPECT_EQ(Show(Cut(two, 100, 5)), "0+12 12+12 ");
  EXPECT_EQ(Show(Cut(two, 12, 5)), "0+12 12+12 ");
}

TEST(TourCutterTest, FedScanByScanItCutsAsTheWholeSession) {
  sensor::RoomSession session;
  std::vector<double> stamps = Path(0, 31);
  for (double t : Path(50, 17)) stamps.push_back(t);
  for (double t : stamps) {
    sensor::LaserScan s;
    s.stamp = t;
    session.scans.push_back(s);
  }
  PipelineOptions o;
  o.local_map.scans_per_map = 15;
  o.min_tour_scans = 4;
  EXPECT_EQ(Show(CutTours(session, o)), Show(Cut(stamps, 15, 4)));
  EXPECT_EQ(Show(CutTours(session, o)), "0+15 15+15 31+15 ");
}

}  // namespace
}  // namespace roomcat::laser
