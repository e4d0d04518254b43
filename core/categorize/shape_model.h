#ifndef ROOMCAT_CORE_CATEGORIZE_SHAPE_MODEL_H_
#define ROOMCAT_CORE_CATEGORIZE_SHAPE_MODEL_H_

// A per-category density of LMVG shapes (lmvg::Shape, issue 8) and the
// naive-Bayes product that adds it to a laser part's distribution:
// P(c | ψ, shape) ∝ P(c | ψ) · p(shape | c). Not in the paper: a roomcat
// addition, off by default, evaluated against eq. (8) alone.
//
// The feature is x = (log major, log minor). Category c's density is a
// Gaussian with its own mean and a covariance shrunk towards the pooled
// within-category one, S_c = (n_c Ŝ_c + κ S) / (n_c + κ), so a category with
// few training LMVGs (the corridors) still gets a usable covariance.

#include <vector>

#include <Eigen/Core>

#include "core/categorize/distribution.h"
#include "core/common/categories.h"
#include "core/common/status.h"
#include "core/lmvg/shape.h"

namespace roomcat::categorize {

struct ShapeModelOptions {
  double shrinkage = 4.0;  // κ, in pseudo-LMVGs
  double ridge = 1e-3;     // added to every covariance's diagonal (log-m²)
  Status Validate() const;
};

class ShapeModel {
 public:
  // `labels[i]` is the category of `shapes[i]`, in [0, num_categories).
  // Categories without a training shape get log p = -inf. InvalidArgument
  // for no shape, mismatched sizes, a label out of range or a non-positive
  // spread.
  static Result<ShapeModel> Fit(const std::vector<lmvg::Shape>& shapes,
                                const std::vector<CategoryId>& labels,
                                int num_categories,
                                const ShapeModelOptions& options = {});

  int num_categories() const { return static_cast<int>(present_.size()); }
  // log p(shape | c) for every category (-inf where c had no training shape).
  Result<std::vector<double>> LogLikelihood(const lmvg::Shape& shape) const;

 private:
  std::vector<char> present_;
  std::vector<Eigen::Vector2d> mean_;
  std::vector<Eigen::Matrix2d> precision_;
  std::vector<double> log_norm_;  // -½ log det(2π S_c)
};

// P ∝ part.p · exp(log_likelihood) (the naive-Bayes product), renormalised.
// The part's own distribution is returned unchanged when the product has no
// mass (every category it gives mass to has log p = -inf) or it is
// unavailable. InvalidArgument when the sizes differ.
Result<Distribution> WithShapeLikelihood(const Distribution& part,
                                         const std::vector<double>& log_likelihood);

}  // namespace roomcat::categorize

#endif  // ROOMCAT_CORE_CATEGORIZE_SHAPE_MODEL_H_
