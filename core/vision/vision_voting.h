#ifndef ROOMCAT_CORE_VISION_VISION_VOTING_H_
#define ROOMCAT_CORE_VISION_VISION_VOTING_H_

// Vision-only categorization (SPEC §10, paper §6.2): each part's affinity to
// the most similar exemplar of every category goes through a softmax with
// temperature τ; an image's distribution is the normalized sum over its
// parts (soft majority vote) and a room's the normalized sum over its
// images.
//
// Why a temperature: affinities are negative distances (e.g. -0.3 .. -1.2
// for unit-norm features), and the paper's plain exp() of them is nearly
// uniform, while exp(-d) for raw CNN activations (distances in the
// hundreds) underflows to 0 / 0. τ sets the scale; CalibrateTemperature
// picks it on training data by maximizing the likelihood of held-out
// training parts' true categories.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/common/categories.h"
#include "core/common/status.h"
#include "core/vision/feature_extractor.h"

namespace roomcat::vision {

// Category-specific exemplars of vision parts.
struct VisionDictionary {
  CategorySet categories;
  // exemplars[c]: one row per exemplar of category c.
  std::vector<FeatureMatrix> exemplars;
  // Optional: sources[c][j] = id of the training image exemplar j came from
  // (lets calibration exclude a part's own image). Empty = unknown.
  std::vector<std::vector<int64_t>> sources;
  // Softmax temperature; must be > 0 to categorize (see CalibrateTemperature).
  double temperature = 0;

  int dimension() const;
  // Categories match exemplars, every category has >= 1 exemplar, equal
  // feature lengths, sources (when given) match the exemplar counts.
  Status Validate() const;
};

// N x C: entry (i, c) = max_j VisionAffinity(parts.row(i),
// exemplars[c].row(j)), skipping exemplars whose source is `exclude_source`
// (when >= 0). A category left without exemplars gets -infinity.
Result<Eigen::MatrixXf> BestCategoryAffinities(
    const FeatureMatrix& parts, const VisionDictionary& dictionary,
    int64_t exclude_source = -1);

// softmax(affinity / temperature), computed stably (max subtracted first),
// so it never underflows to all zeros. -infinity entries get probability 0.
std::vector<double> TemperatureSoftmax(
    const Eigen::Ref<const Eigen::RowVectorXf>& affinities, double temperature);

// Per-image soft vote over its parts (the normalized sum of their softmax
// distributions). INVALID_ARGUMENT when there are no parts, the feature
// length differs, or the dictionary has no temperature. `exclude_source` as
// for BestCategoryAffinities (training scores its rooms without their own
// exemplars).
Result<std::vector<double>> CategorizeImage(const FeatureMatrix& parts,
                                            const VisionDictionary& dictionary,
                                            int64_t exclude_source = -1);

// Per-room soft vote: the normalized sum of the images' distributions.
// INVALID_ARGUMENT on no images or mismatched lengths.
Result<std::vector<double>> VoteRoom(
    const std::vector<std::vector<double>>& image_distributions);

// The index of the largest entry (the MAP category).
CategoryId ArgMax(const std::vector<double>& distribution);

struct TemperatureCalibrationOptions {
  // Search τ over [spread * lo_factor, spread * hi_factor], spread = median
  // over parts of the (max - min) of their finite category affinities.
  double lo_factor = 1e-3;
  double hi_factor = 1e3;
  // Log-spaced grid points, then golden-section refinement steps.
  int grid_points = 61;
  int refine_iterations = 40;

  Status Validate() const;
};

struct TemperatureCalibration {
  double temperature = 0;
  // Mean negative log-likelihood of the true categories at `temperature`.
  double mean_nll = 0;
  // True when the optimum hit an end of the search range (e.g. perfectly
  // separable training parts drive τ to 0): the value is then a bound.
  bool at_bound = false;
};

// Picks τ maximizing Σ_i log softmax(best_affinities.row(i) / τ)[labels[i]].
// Rows must come from parts NOT in the dictionary (or with their own image
// excluded, see BestCategoryAffinities), else the own exemplar (distance 0)
// makes every τ look perfect.
Result<TemperatureCalibration> CalibrateTemperature(
    const Eigen::MatrixXf& best_affinities,
    const std::vector<CategoryId>& labels,
    const TemperatureCalibrationOptions& options = {});

}  // namespace roomcat::vision

#endif  // ROOMCAT_CORE_VISION_VISION_VOTING_H_
