#ifndef ROOMCAT_CORE_CATEGORIZE_DISTRIBUTION_H_
#define ROOMCAT_CORE_CATEGORIZE_DISTRIBUTION_H_

// Category distributions, the laser vote of eq. (8), soft majority voting and
// the linear opinion pool of eq. (9) (paper §6, SPEC §10).

#include <string_view>
#include <vector>

#include "core/common/categories.h"
#include "core/common/status.h"

namespace roomcat::categorize {

// A probability distribution over a dictionary's categories; `available` is
// false when the modality saw no data (then `p` is uniform and carries no
// vote).
struct Distribution {
  std::vector<double> p;
  bool available = false;

  static Distribution Unavailable(int num_categories);
  int size() const { return static_cast<int>(p.size()); }
  // The most probable category (lowest index on ties); -1 when empty.
  CategoryId Map() const;
};

// How a part's affinities to one category's exemplars become μ_i.
// w of eq. (9), the laser's share of the linear opinion pool: the paper's
// value (§7.3.3), the default wherever w is not learned.
inline constexpr double kPaperLaserWeight = 0.88;

enum class LaserVote {
  kMean,  // paper eq. (8): the mean ψ over the category's exemplars
  kBest,  // the best (largest) ψ, as the vision vote does (evaluation variant)
};
const char* LaserVoteName(LaserVote v);  // "mean" | "best"
// "mean" | "best"; INVALID_ARGUMENT naming the value otherwise.
Result<LaserVote> ParseLaserVote(std::string_view name);

// μ_i of one category: the mean (or, kBest, the largest) of a part's ψ to
// that category's exemplars; 0 when there is none.
double LaserCategoryScore(const std::vector<double>& psi, LaserVote vote);

// Eq. (8): μ_i = mean ψ between a part and the exemplars of category i
// (kBest: the largest of them); P_i = μ_i / Σ_j μ_j. `psi[i]` holds the
// affinities to category i's exemplars (an empty category has μ_i = 0).
// All μ = 0 gives a uniform distribution (the part is uninformative, not an
// error). ψ must be finite and ≥ 0.
Result<Distribution> LaserPartDistribution(const std::vector<std::vector<double>>& psi,
                                           LaserVote vote = LaserVote::kMean);

// One part's laser distribution as the runtime computes it: eq. (8)
// (LaserPartDistribution) when `temperature` is 0, else softmax(μ/τ) of the
// μ_i of LaserCategoryScore, where a category without exemplars gets P = 0.
Result<Distribution> LaserVoteDistribution(const std::vector<std::vector<double>>& psi,
                                           LaserVote vote, double temperature);

// The soft majority vote: each available part distribution votes with its
// probabilities; the room's distribution is the normalized sum. No available
// part gives an unavailable distribution.
Result<Distribution> SoftVote(const std::vector<Distribution>& parts, int num_categories);

// Eq. (9) with two experts: P = w·P_laser + (1−w)·P_vision. A missing
// modality gives the other weight 1; both missing → unavailable.
Result<Distribution> Fuse(const Distribution& laser, const Distribution& vision,
                          double laser_weight);

// Softmax of `scores / temperature` (numerically stable). Used for vision
// part votes, whose affinities are negative distances (paper §6.2).
Result<Distribution> Softmax(const std::vector<double>& scores, double temperature);

}  // namespace roomcat::categorize

#endif  // ROOMCAT_CORE_CATEGORIZE_DISTRIBUTION_H_
