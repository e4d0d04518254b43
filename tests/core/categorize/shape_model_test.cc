// categorize::ShapeModel (a Gaussian per category on log shape spreads) and
// the naive-Bayes product that adds it to a part's distribution.

#include "core/categorize/shape_model.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace roomcat::categorize {
namespace {

lmvg::Shape S(double major, double minor) { return {major, minor}; }

// Category 0: long and narrow around (4 m, 0.5 m); category 1: square
// around (2 m, 2 m); category 2 has no training shape.
ShapeModel TwoShapes() {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<lmvg::Shape> shapes;
  std::vector<CategoryId> labels;
  for (int i = 0; i < 40; ++i) {
    shapes.push_back(S(4 * std::exp(noise(rng)), 0.5 * std::exp(noise(rng))));
    labels.push_back(0);
    shapes.push_back(S(2 * std::exp(noise(rng)), 2 * std::exp(noise(rng))));
    labels.push_back(1);
  }
  auto m = ShapeModel::Fit(shapes, labels, 3);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return *m;
}

TEST(ShapeModelTest, EachCategoryIsMostLikelyNearItsOwnShapes) {
  const ShapeModel m = TwoShapes();
  auto narrow = m.LogLikelihood(S(4.2, 0.45));
  auto square = m.LogLikelihood(S(1.9, 2.1));
  ASSERT_TRUE(narrow.ok() && square.ok());
  EXPECT_GT((*narrow)[0], (*narrow)[1] + 10);
  EXPECT_GT((*square)[1], (*square)[0] + 10);
  EXPECT_EQ((*narrow)[2], -std::numeric_limits<double>::infinity());
}

TEST(ShapeModelTest, ALoneShapeStillGetsTheShrunkCovariance) {
  // Category 1 has one training shape: its own scatter is zero, and the
  // pooled covariance (from category 0) keeps its density finite and broad.
  std::vector<lmvg::Shape> shapes = {S(1, 1), S(2, 1), S(1, 2), S(2, 2), S(3, 0.5)};
  std::vector<CategoryId> labels = {0, 0, 0, 0, 1};
  auto m = ShapeModel::Fit(shapes, labels, 2);
  ASSERT_TRUE(m.ok());
  auto at = m->LogLikelihood(S(3, 0.5));
  auto near = m->LogLikelihood(S(3.3, 0.55));
  ASSERT_TRUE(at.ok() && near.ok());
  EXPECT_TRUE(std::isfinite((*at)[1]));
  EXPECT_GT((*at)[1], (*near)[1]);
  EXPECT_GT((*near)[1] - (*at)[1], -5.0);  // 10 % away is not implausible
}

TEST(ShapeModelTest, BadInputIsNamed) {
  auto none = ShapeModel::Fit({}, {}, 2);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("no training shape"), std::string::npos);
  auto sizes = ShapeModel::Fit({S(1, 1)}, {0, 1}, 2);
  ASSERT_FALSE(sizes.ok());
  EXPECT_NE(sizes.status().message().find("1 shapes but 2 labels"), std::string::npos);
  auto label = ShapeModel::Fit({S(1, 1)}, {5}, 2);
  ASSERT_FALSE(label.ok());
  EXPECT_NE(label.status().message().find("label 5"), std::string::npos);
  auto zero = ShapeModel::Fit({S(1, 0)}, {0}, 2);
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.status().message().find("shape 0"), std::string::npos);
  auto shrink = ShapeModel::Fit({S(1, 1)}, {0}, 2, {.shrinkage = -1});
  ASSERT_FALSE(shrink.ok());
  EXPECT_NE(shrink.status().message().find("shrinkage"), std::string::npos);
  auto ll = TwoShapes().LogLikelihood(S(NAN, 1));
  ASSERT_FALSE(ll.ok());
}

TEST(ShapeModelTest, TheProductReweightsAndRenormalises) {
  Distribution part{{0.5, 0.25, 0.25}, true};
  // Likelihoods 1 : 4 : 0 (log 0, log 4, -inf).
  auto d = WithShapeLikelihood(part, {0.0, std::log(4.0), -INFINITY});
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d->p[0], 0.5 / 1.5, 1e-12);
  EXPECT_NEAR(d->p[1], 1.0 / 1.5, 1e-12);
  EXPECT_EQ(d->p[2], 0.0);
  // Huge log-likelihoods do not overflow: only differences count.
  auto big = WithShapeLikelihood(part, {1000.0, 1000.0 + std::log(4.0), 900.0});
  ASSERT_TRUE(big.ok());
  EXPECT_NEAR(big->p[1], d->p[1], 1e-9);
}

TEST(ShapeModelTest, NoMassLeftKeepsThePartsOwnDistribution) {
  Distribution part{{0.0, 0.0, 1.0}, true};
  auto d = WithShapeLikelihood(part, {0.0, 0.0, -INFINITY});
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->p, part.p);
  auto unavailable = WithShapeLikelihood(Distribution::Unavailable(3), {0, 0, 0});
  ASSERT_TRUE(unavailable.ok());
  EXPECT_FALSE(unavailable->available);
  EXPECT_FALSE(WithShapeLikelihood(part, {0.0}).ok());
}

}  // namespace
}  // namespace roomcat::categorize
