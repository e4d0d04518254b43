#include "core/vision/vision_voting.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/common/options.h"
#include "core/vision/vision_affinity.h"

namespace roomcat::vision {
namespace {

constexpr float kNegInf = -std::numeric_limits<float>::infinity();

// Mean negative log-likelihood of `labels` under softmax(rows / tau), each
// term -log max(p, 1e-300) as TemperatureSoftmax's p would give, but as a
// log-sum-exp with no allocation: the calibration's grid and golden-section
// search evaluate it ~100 times per fit, and the evaluation fits per fold.
double MeanNll(const Eigen::MatrixXf& rows,
               const std::vector<CategoryId>& labels, double tau) {
  const double cap = -std::log(1e-300);
  double total = 0;
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    const float m = rows.row(i).maxCoeff();
    if (!std::isfinite(m)) {  // uniform, as TemperatureSoftmax
      total += std::log(static_cast<double>(rows.cols()));
      continue;
    }
    const float own = rows(i, labels[i]);
    if (!std::isfinite(own)) {  // p = 0
      total += cap;
      continue;
    }
    double sum = 0;
    for (Eigen::Index c = 0; c < rows.cols(); ++c) {
      const float a = rows(i, c);
      if (std::isfinite(a)) sum += std::exp((static_cast<double>(a) - m) / tau);
    }
    total += std::min(cap, std::log(sum) - (static_cast<double>(own) - m) / tau);
  }
  return total / static_cast<double>(rows.rows());
}

}  // namespace

int VisionDictionary::dimension() const {
  return exemplars.empty() ? 0 : static_cast<int>(exemplars.front().cols());
}

Status VisionDictionary::Validate() const {
  if (categories.empty())
    return InvalidArgumentError("vision dictionary: no categories");
  if (static_cast<int>(exemplars.size()) != categories.size()) {
    return InvalidArgumentError(
        "vision dictionary: " + std::to_string(exemplars.size()) +
        " exemplar sets for " + std::to_string(categories.size()) +
        " categories");
  }
  for (int c = 0; c < categories.size(); ++c) {
    if (exemplars[c].rows() == 0) {
      return InvalidArgumentError("vision dictionary: category " +
                                  categories.name(c) + " has no exemplars");
    }
    if (exemplars[c].cols() != exemplars[0].cols()) {
      return InvalidArgumentError(
          "vision dictionary: category " + categories.name(c) +
          " has feature length " + std::to_string(exemplars[c].cols()) +
          ", expected " + std::to_string(exemplars[0].cols()));
    }
  }
  if (!sources.empty()) {
    if (sources.size() != exemplars.size()) {
      return InvalidArgumentError(
          "vision dictionary: sources do not match the categories");
    }
    for (size_t c = 0; c < sources.size(); ++c) {
      if (static_cast<Eigen::Index>(sources[c].size()) != exemplars[c].rows()) {
        return InvalidArgumentError(
            "vision dictionary: category " +
            categories.name(static_cast<int>(c)) +
            " has a source count different from its exemplar count");
      }
    }
  }
  return Status::Ok();
}

Result<Eigen::MatrixXf> BestCategoryAffinities(
    const FeatureMatrix& parts, const VisionDictionary& dictionary,
    int64_t exclude_source) {
  RC_RETURN_IF_ERROR(dictionary.Validate());
  if (parts.cols() != dictionary.dimension()) {
    return InvalidArgumentError(
        "vision: parts have feature length " + std::to_string(parts.cols()) +
        ", the dictionary " + std::to_string(dictionary.dimension()));
  }
  const bool exclude = exclude_source >= 0 && !dictionary.sources.empty();
  Eigen::MatrixXf best(parts.rows(), dictionary.categories.size());
  for (int c = 0; c < dictionary.categories.size(); ++c) {
    const Eigen::MatrixXf a =
        PairwiseVisionAffinity(parts, dictionary.exemplars[c]);
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      float m = kNegInf;
      for (Eigen::Index j = 0; j < a.cols(); ++j) {
        if (exclude && dictionary.sources[c][j] == exclude_source) continue;
        m = std::max(m, a(i, j));
      }
      best(i, c) = m;
    }
  }
  return best;
}

std::vector<double> TemperatureSoftmax(
    const Eigen::Ref<const Eigen::RowVectorXf>& affinities,
    double temperature) {
  std::vector<double> p(affinities.size(), 0.0);
  const float m = affinities.maxCoeff();
  if (!std::isfinite(m)) {  // nothing to compare against: uniform
    std::fill(p.begin(), p.end(), 1.0 / static_cast<double>(p.size()));
    return p;
  }
  double sum = 0;
  for (Eigen::Index c = 0; c < affinities.size(); ++c) {
    if (!std::isfinite(affinities[c])) continue;
    p[c] = std::exp((static_cast<double>(affinities[c]) - m) / temperature);
    sum += p[c];
  }
  for (double& v : p) v /= sum;  // sum >= 1: the max term is exp(0)
  return p;
}

Result<std::vector<double>> CategorizeImage(
    const FeatureMatrix& parts, const VisionDictionary& dictionary,
    int64_t exclude_source) {
  if (parts.rows() == 0)
    return InvalidArgumentError("vision: image has no parts");
  if (!(dictionary.temperature > 0) || !std::isfinite(dictionary.temperature)) {
    return InvalidArgumentError(
        "vision dictionary: temperature must be > 0 (calibrate it)");
  }
  RC_ASSIGN_OR_RETURN(const Eigen::MatrixXf best,
                      BestCategoryAffinities(parts, dictionary, exclude_source));
  std::vector<double> votes(dictionary.categories.size(), 0.0);
  for (Eigen::Index i = 0; i < best.rows(); ++i) {
    const std::vector<double> p =
        TemperatureSoftmax(best.row(i), dictionary.temperature);
    for (size_t c = 0; c < p.size(); ++c) votes[c] += p[c];
  }
  for (double& v : votes) v /= static_cast<double>(best.rows());
  return votes;
}

Result<std::vector<double>> VoteRoom(
    const std::vector<std::vector<double>>& image_distributions) {
  if (image_distributions.empty())
    return InvalidArgumentError("vision: room has no images");
  std::vector<double> votes(image_distributions.front().size(), 0.0);
  for (size_t i = 0; i < image_distributions.size(); ++i) {
    if (image_distributions[i].size() != votes.size()) {
      return InvalidArgumentError(
          "vision: image " + std::to_string(i) + " has " +
          std::to_string(image_distributions[i].size()) +
          " categories, expected " + std::to_string(votes.size()));
    }
    for (size_t c = 0; c < votes.size(); ++c)
      votes[c] += image_distributions[i][c];
  }
  double sum = 0;
  for (double v : votes) sum += v;
  if (!(sum > 0))
    return InvalidArgumentError("vision: image distributions sum to zero");
  for (double& v : votes) v /= sum;
  return votes;
}

CategoryId ArgMax(const std::vector<double>& distribution) {
  return static_cast<CategoryId>(
      std::max_element(distribution.begin(), distribution.end()) -
      distribution.begin());
}

Status TemperatureCalibrationOptions::Validate() const {
  RC_RETURN_IF_ERROR(FirstError(
      {CheckPositive("vision.calibration.lo_factor", lo_factor),
       CheckPositive("vision.calibration.hi_factor", hi_factor),
       CheckRange("vision.calibration.grid_points", grid_points, 3, 1e5),
       CheckRange("vision.calibration.refine_iterations", refine_iterations, 0,
                  1e4)}));
  if (lo_factor >= hi_factor) {
    return InvalidArgumentError(
        "vision.calibration.lo_factor must be < hi_factor");
  }
  return Status::Ok();
}

Result<TemperatureCalibration> CalibrateTemperature(
    const Eigen::MatrixXf& best_affinities,
    const std::vector<CategoryId>& labels,
    const TemperatureCalibrationOptions& options) {
  RC_RETURN_IF_ERROR(options.Validate());
  if (best_affinities.rows() == 0) {
    return InvalidArgumentError("vision.calibration: no calibration parts");
  }
  if (static_cast<Eigen::Index>(labels.size()) != best_affinities.rows()) {
    return InvalidArgumentError(
        "vision.calibration: " + std::to_string(labels.size()) +
        " labels for " + std::to_string(best_affinities.rows()) + " parts");
  }
  for (CategoryId y : labels) {
    if (y < 0 || y >= best_affinities.cols()) {
      return InvalidArgumentError("vision.calibration: label " +
                                  std::to_string(y) +
                                  " is not a category index");
    }
  }
  // The scale of the affinity differences sets the search range.
  std::vector<double> spreads;
  for (Eigen::Index i = 0; i < best_affinities.rows(); ++i) {
    float lo = std::numeric_limits<float>::infinity(), hi = kNegInf;
    for (Eigen::Index c = 0; c < best_affinities.cols(); ++c) {
      const float a = best_affinities(i, c);
      if (!std::isfinite(a)) continue;
      lo = std::min(lo, a);
      hi = std::max(hi, a);
    }
    if (hi > lo) spreads.push_back(hi - lo);
  }
  double spread = 1.0;
  if (!spreads.empty()) {
    std::nth_element(spreads.begin(), spreads.begin() + spreads.size() / 2,
                     spreads.end());
    spread = spreads[spreads.size() / 2];
  }
  const double log_lo = std::log(spread * options.lo_factor);
  const double log_hi = std::log(spread * options.hi_factor);
  auto nll = [&](double log_tau) {
    return MeanNll(best_affinities, labels, std::exp(log_tau));
  };

  int best_k = 0;
  double best_nll = std::numeric_limits<double>::infinity();
  const double step = (log_hi - log_lo) / (options.grid_points - 1);
  for (int k = 0; k < options.grid_points; ++k) {
    const double v = nll(log_lo + k * step);
    if (v < best_nll) {
      best_nll = v;
      best_k = k;
    }
  }
  // Golden-section search inside the grid cell pair around the best point.
  double a = log_lo + std::max(0, best_k - 1) * step;
  double b = log_lo + std::min(options.grid_points - 1, best_k + 1) * step;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = nll(x1), f2 = nll(x2);
  for (int it = 0; it < options.refine_iterations; ++it) {
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = nll(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = nll(x2);
    }
  }
  double log_tau = log_lo + best_k * step;
  if (std::min(f1, f2) < best_nll) {
    log_tau = f1 < f2 ? x1 : x2;
    best_nll = std::min(f1, f2);
  }
  TemperatureCalibration result;
  result.temperature = std::exp(log_tau);
  result.mean_nll = best_nll;
  result.at_bound = best_k == 0 || best_k == options.grid_points - 1;
  return result;
}

}  // namespace roomcat::vision
