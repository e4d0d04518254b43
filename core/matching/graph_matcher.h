#ifndef ROOMCAT_CORE_MATCHING_GRAPH_MATCHER_H_
#define ROOMCAT_CORE_MATCHING_GRAPH_MATCHER_H_

// LMVG graph matching and the affinity ψ (SPEC §7, paper §3.2.1, eq. 5).
//
//   RC_ASSIGN_OR_RETURN(auto matcher, MakeFastMatcher(options));
//   RC_ASSIGN_OR_RETURN(MatchResult r, matcher->Match(g1, g2));
//   double psi = r.psi;  // in [0, 1]; ψ(g1, g2) == ψ(g2, g1)
//
// Two implementations of one interface: MakeReferenceMatcher (dense M, plain
// loops; for tests, limited by max_dense_entries) and MakeFastMatcher (the
// one to use). Both are thread-safe: Match is const and keeps no state.

#include <cstdint>
#include <memory>
#include <string_view>
#include <utility>
#include <vector>

#include "core/common/status.h"
#include "core/lmvg/lmvg.h"
#include "core/matching/affinity.h"
#include "core/matching/ipfp.h"
#include "core/matching/matching_options.h"

namespace roomcat::matching {

struct MatchResult {
  // ψ = NormalizePsi(x*ᵀ M x*, ...) per options.psi_normalization (default
  // x*ᵀ M x* / (|G1| |G2|)), clamped to [0, 1]; 0 when either graph is
  // empty.
  double psi = 0.0;
  // x*ᵀ M x*, unclamped.
  double score = 0.0;
  // (node of g1, node of g2) in the caller's argument order. Through ρ a
  // node of the smaller graph may appear twice.
  std::vector<std::pair<int, int>> assignment;
  int power_iterations = 0;
  int ipfp_iterations = 0;
  // Assignments the solver considered (n1·n2 unless pruned).
  std::int64_t candidate_assignments = 0;
  bool pruned = false;
  // Bytes of the affinity representation (dense M, edge-pair table, ...).
  std::int64_t affinity_bytes = 0;
};

class GraphMatcher {
 public:
  virtual ~GraphMatcher() = default;

  // Validates both graphs (finite η / positions, non-zero normals), orders
  // the pair canonically (smaller graph first, ties by content hash) so the
  // answer is symmetric, and solves. Empty graphs give ψ = 0.
  Result<MatchResult> Match(const lmvg::Graph& g1, const lmvg::Graph& g2) const;

  virtual std::string_view name() const = 0;
  const MatchingOptions& options() const { return options_; }

 protected:
  explicit GraphMatcher(const MatchingOptions& options) : options_(options) {}

  // g1 and g2 non-empty with g1.size() <= g2.size(). Fills everything but
  // psi/score/assignment-order, which Match derives.
  virtual Result<MatchResult> MatchOrdered(
      const AffinityModel& model) const = 0;

 private:
  MatchingOptions options_;
};

// ψ from a matching score s of graphs of n1 and n2 nodes, clamped to
// [0, 1]; 0 when a graph is empty. The one formula both the matcher and the
// evaluation (which derives ψ from cached scores) use.
double NormalizePsi(double score, int n1, int n2, PsiNormalization mode);

// Dense reference: materializes M ((n1·n2)² doubles); RESOURCE_EXHAUSTED
// above options.max_dense_entries.
Result<std::unique_ptr<GraphMatcher>> MakeReferenceMatcher(
    const MatchingOptions& options);

// Fast solver (see fast_matcher.cc): exact edge-pair table, or pruned
// candidate assignments per options.pruning.
Result<std::unique_ptr<GraphMatcher>> MakeFastMatcher(
    const MatchingOptions& options);

}  // namespace roomcat::matching

#endif  // ROOMCAT_CORE_MATCHING_GRAPH_MATCHER_H_
