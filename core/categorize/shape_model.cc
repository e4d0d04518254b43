#include "core/categorize/shape_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/LU>

namespace roomcat::categorize {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

Eigen::Vector2d FeatureOf(const lmvg::Shape& s) {
  return {std::log(s.major), std::log(s.minor)};
}

Status CheckShape(const lmvg::Shape& s, const std::string& what) {
  if (!(s.major > 0) || !(s.minor > 0) || !std::isfinite(s.major) || !std::isfinite(s.minor)) {
    return InvalidArgumentError(what + " has spreads (" + std::to_string(s.major) + ", " +
                                std::to_string(s.minor) + "); both must be positive and finite");
  }
  return Status::Ok();
}

}  // namespace

Status ShapeModelOptions::Validate() const {
  if (!(shrinkage >= 0) || !std::isfinite(shrinkage))
    return InvalidArgumentError("shape shrinkage must be finite and ≥ 0, got " +
                                std::to_string(shrinkage));
  if (!(ridge > 0) || !std::isfinite(ridge))
    return InvalidArgumentError("shape ridge must be finite and > 0, got " + std::to_string(ridge));
  return Status::Ok();
}

Result<ShapeModel> ShapeModel::Fit(const std::vector<lmvg::Shape>& shapes,
                                   const std::vector<CategoryId>& labels, int num_categories,
                                   const ShapeModelOptions& options) {
  RC_RETURN_IF_ERROR(options.Validate());
  if (num_categories < 1) return InvalidArgumentError("a shape model needs ≥ 1 category");
  if (shapes.empty()) return InvalidArgumentError("no training shape for the shape model");
  if (shapes.size() != labels.size()) {
    return InvalidArgumentError(std::to_string(shapes.size()) + " shapes but " +
                                std::to_string(labels.size()) + " labels");
  }
  const int k = num_categories;
  std::vector<Eigen::Vector2d> sum(k, Eigen::Vector2d::Zero());
  std::vector<int> count(k, 0);
  for (size_t i = 0; i < shapes.size(); ++i) {
    if (labels[i] < 0 || labels[i] >= k) {
      return InvalidArgumentError("shape " + std::to_string(i) + " has label " +
                                  std::to_string(labels[i]) + ", outside [0, " +
                                  std::to_string(k) + ")");
    }
    RC_RETURN_IF_ERROR(CheckShape(shapes[i], "shape " + std::to_string(i)));
    sum[labels[i]] += FeatureOf(shapes[i]);
    ++count[labels[i]];
  }
  ShapeModel m;
  m.present_.assign(k, 0);
  m.mean_.assign(k, Eigen::Vector2d::Zero());
  m.precision_.assign(k, Eigen::Matrix2d::Identity());
  m.log_norm_.assign(k, kNegInf);
  std::vector<Eigen::Matrix2d> scatter(k, Eigen::Matrix2d::Zero());
  for (int c = 0; c < k; ++c) {
    if (count[c] > 0) m.mean_[c] = sum[c] / count[c];
  }
  Eigen::Matrix2d pooled = Eigen::Matrix2d::Zero();
  int present = 0;
  for (size_t i = 0; i < shapes.size(); ++i) {
    const Eigen::Vector2d d = FeatureOf(shapes[i]) - m.mean_[labels[i]];
    scatter[labels[i]] += d * d.transpose();
  }
  for (int c = 0; c < k; ++c) {
    if (count[c] == 0) continue;
    ++present;
    pooled += scatter[c];
  }
  const int dof = static_cast<int>(shapes.size()) - present;
  if (dof > 0) pooled /= dof;
  const Eigen::Matrix2d ridge = options.ridge * Eigen::Matrix2d::Identity();
  for (int c = 0; c < k; ++c) {
    if (count[c] == 0) continue;
    const Eigen::Matrix2d s =
        (scatter[c] + options.shrinkage * pooled) / (count[c] + options.shrinkage) + ridge;
    m.present_[c] = 1;
    m.precision_[c] = s.inverse();
    m.log_norm_[c] = -0.5 * std::log((2 * M_PI * s).determinant());
  }
  return m;
}

Result<std::vector<double>> ShapeModel::LogLikelihood(const lmvg::Shape& shape) const {
  RC_RETURN_IF_ERROR(CheckShape(shape, "the shape"));
  const Eigen::Vector2d x = FeatureOf(shape);
  std::vector<double> out(present_.size(), kNegInf);
  for (size_t c = 0; c < present_.size(); ++c) {
    if (!present_[c]) continue;
    const Eigen::Vector2d d = x - mean_[c];
    out[c] = log_norm_[c] - 0.5 * d.dot(precision_[c] * d);
  }
  return out;
}

Result<Distribution> WithShapeLikelihood(const Distribution& part,
                                         const std::vector<double>& log_likelihood) {
  if (log_likelihood.size() != part.p.size()) {
    return InvalidArgumentError("shape log-likelihood has " + std::to_string(log_likelihood.size()) +
                                " categories, the distribution " + std::to_string(part.p.size()));
  }
  if (!part.available) return part;
  double top = kNegInf;
  for (size_t c = 0; c < part.p.size(); ++c) {
    if (part.p[c] > 0) top = std::max(top, log_likelihood[c]);
  }
  if (top == kNegInf) return part;
  Distribution out = part;
  double total = 0;
  for (size_t c = 0; c < out.p.size(); ++c) {
    out.p[c] = part.p[c] > 0 ? part.p[c] * std::exp(log_likelihood[c] - top) : 0.0;
    total += out.p[c];
  }
  if (!(total > 0)) return part;
  for (double& v : out.p) v /= total;
  return out;
}

}  // namespace roomcat::categorize
