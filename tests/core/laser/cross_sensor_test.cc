// docs/spec.md §4.2: any scan geometry in, one beam pattern out. A room
// scanned along one path by two lasers gives LMVGs of similar size, and ψ
// between them close to ψ between two URG-04LX passes of the same room.
// The lidar is tested at the URG's range noise: at its own 2 % the LMVG
// grows by a third and ψ falls to 0.81 of the same-laser figure, and a URG
// with 2 % noise does the same (48 nodes, 0.85): that is range noise, not
// the beam pattern (docs/spec.md §4.2).

#include <gtest/gtest.h>

#include <cstdio>
#include <numbers>
#include <vector>

#include "core/laser/pipeline.h"
#include "core/matching/graph_matcher.h"
#include "tests/core/laser/scan_fixtures.h"

namespace roomcat::laser {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

const Vocabulary& Vocab() {
  static const Vocabulary* v = [] {
    const auto scans = testing::TrainingScans(30, /*seed=*/21);
    std::vector<ScanView> views;
    for (const auto& s : scans) views.push_back(s.view());
    return new Vocabulary(Vocabulary::LearnFromScans(views).value());
  }();
  return *v;
}

// core/sim/DATASET.md "Sensors": the low-cost 360° lidar and the 270° scanner.
testing::ScanSpec Lidar360() {
  testing::ScanSpec s;
  s.beams = 360;
  s.angle_increment = 1.0 * kDeg;
  s.angle_min = -179.5 * kDeg;
  s.range_min = 0.15;
  s.range_max = 12.0;
  s.noise_near = 0.02;
  s.noise_fraction = 0.02;
  s.dropout = 0.01;
  return s;
}
testing::ScanSpec Scanner270() {
  testing::ScanSpec s;
  s.beams = 811;
  s.angle_increment = (1.0 / 3.0) * kDeg;
  s.angle_min = -135.0 * kDeg;
  s.range_min = 0.05;
  s.range_max = 25.0;
  s.noise_near = 0.01;
  s.noise_fraction = 0.005;
  s.dropout = 0.005;
  return s;
}

lmvg::Graph OneLmvg(const testing::ScanSpec& spec, std::uint32_t seed) {
  const auto room = testing::FurnishedRoom(4.5, 3.5);
  const auto truth = testing::LoopPath({2.25, 1.75}, 0.9, 0.7, 60);
  const auto session = testing::SimulateTour(room, truth, spec, 0.03, 0.03, seed);
  PipelineOptions o;
  o.local_map.scans_per_map = 60;
  auto tours = BuildSessionLmvgs(session, Vocab(), o);
  EXPECT_TRUE(tours.ok()) << tours.status().ToString();
  EXPECT_EQ(tours.ok() ? tours->size() : 0u, 1u);
  return tours.ok() && !tours->empty() ? (*tours)[0].graph : lmvg::Graph();
}

TEST(CrossSensorTest, TwoLasersGiveLmvgsOfSimilarSizeAndPsiNearTheSameLasers) {
  auto matcher = matching::MakeFastMatcher({});
  ASSERT_TRUE(matcher.ok()) << matcher.status().ToString();
  const lmvg::Graph urg = OneLmvg(testing::NoisyHokuyo(), 1);
  const lmvg::Graph urg2 = OneLmvg(testing::NoisyHokuyo(), 2);
  ASSERT_GT(urg.size(), 10);
  const double same = (*matcher)->Match(urg, urg2)->psi;
  ASSERT_GT(same, 0.0);
  testing::ScanSpec lidar = Lidar360();
  lidar.noise_near = 0.01;  // the URG's noise: the beam pattern alone
  lidar.noise_fraction = 0.01;
  const std::pair<const char*, testing::ScanSpec> others[] = {{"lidar-360 (1 % noise)", lidar},
                                                              {"scanner-270", Scanner270()}};
  for (const auto& [name, spec] : others) {
    SCOPED_TRACE(name);
    const lmvg::Graph g = OneLmvg(spec, 3);
    const double psi = (*matcher)->Match(urg, g)->psi;
    std::printf("%s: %d nodes (urg-04lx %d, %d); psi to urg %.4f, urg to urg %.4f, ratio %.3f\n",
                name, g.size(), urg.size(), urg2.size(), psi, same, psi / same);
    EXPECT_NEAR(g.size(), urg.size(), 0.2 * urg.size());
    EXPECT_GT(psi / same, 0.9);
  }
}

}  // namespace
}  // namespace roomcat::laser
