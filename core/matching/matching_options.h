#ifndef ROOMCAT_CORE_MATCHING_MATCHING_OPTIONS_H_
#define ROOMCAT_CORE_MATCHING_MATCHING_OPTIONS_H_

// Tunables of LMVG graph matching (SPEC §7, paper §3.2.1).

#include <cstdint>
#include <string_view>

#include "core/common/status.h"

namespace roomcat::matching {

// When the fast solver restricts the assignments it considers (see
// fast_matcher.h). Pruning changes ψ (it can only find a solution among the
// kept assignments); tests/bench/RESULTS.md reports by how much.
enum class PruningMode {
  kOff,   // exact: every assignment (i1, i2) is a candidate
  kOn,    // always keep only candidates_per_node partners per node
  kAuto,  // exact unless the exact affinity table would exceed
          // max_exact_table_entries
};

struct PruningOptions {
  PruningMode mode = PruningMode::kAuto;
  // kAuto prunes above this many floats in the exact table (about
  // n1²/2 · n2²/2 plus row padding: 100 x 100 nodes need 26.7 M, 124 x 124
  // 62 M; 64 M floats = 256 MB).
  std::int64_t max_exact_table_entries = 64'000'000;
  // Partners kept per node of either graph, ranked by an approximate M·1.
  int candidates_per_node = 24;
  // Histogram bins for that approximation: interior-normal angle over [0, π]
  // ...
  int angle_bins = 16;
  // ... and log-distance over the range of both graphs' edge lengths.
  int log_distance_bins = 16;
  // Edge lengths outside [min_distance, max_distance] metres fall in the end
  // bins.
  double min_distance = 0.05;
  double max_distance = 25.0;

  Status Validate() const;
};

// How ψ normalises the matching score s = x*ᵀ M x* (SPEC §7, paper eq. 5).
// s grows roughly with the square of the number of matched nodes, so the
// paper's |G1||G2| makes ψ small for every pair of graphs of unequal size;
// min² is the size-robust alternative measured in
// docs/experiments/2026-12-13-psi-normalisation.md. (A self-normalised
// s / sqrt(s11 s22) is not offered: f1(η, η) = f2(e, e) = 1, so the
// identity's s_ii = |G_i|² and it equals kProduct.)
enum class PsiNormalization {
  kProduct,     // s / (|G1| |G2|): paper eq. 5 (the default)
  kMinSquared,  // s / min(|G1|, |G2|)²: a graph contained in another scores
                // as if it were that graph
};
const char* PsiNormalizationName(PsiNormalization n);  // product|min
Result<PsiNormalization> ParsePsiNormalization(std::string_view name);

struct MatchingOptions {
  double sigma_eta = 0.2;  // σ_η of f1, node curvature tolerance (paper §7.1.3)
  double sigma_d = 0.2;       // σ_D of f2, relative edge-length tolerance
  double sigma_alpha = 0.35;  // σ_α of f2, normal-angle tolerance, radians
  // ρ: one node of the smaller graph may take two nodes of the larger graph
  // lying at most this far apart, metres (SPEC §7).
  double merge_radius = 0.25;

  // Spectral matching (Leordeanu & Hebert 2005): power iteration on M.
  int power_max_iterations = 100;
  // Stop when the unit iterate moves less than this (L2). IPFP only needs a
  // start: on 40 seeded pairs ψ was identical for 1e-3 … 1e-7 (RESULTS.md).
  double power_tolerance = 1e-5;

  // IPFP (Leordeanu et al. 2009).
  int ipfp_max_iterations = 50;
  // Stop when the continuous solution moves less than this (max norm).
  double ipfp_tolerance = 1e-9;

  // The dense reference refuses (RESOURCE_EXHAUSTED) when M would have more
  // entries than this ((n1·n2)² doubles; 50 M = 400 MB).
  std::int64_t max_dense_entries = 50'000'000;

  // The fast solver keeps, per thread, its largest exact table of at most
  // this many bytes for the next match instead of freeing it (fresh tables'
  // page faults were ~20 % of batch time at 33 nodes); 0 never keeps one.
  // 32 MB covers tables up to about 74 x 74 nodes.
  std::int64_t max_retained_table_bytes = 32 << 20;

  // Exact tables up to this many bytes use the M·x kernel that handles
  // several table rows per load of x and y (best while the table stays in
  // cache); larger tables stream row by row (best when memory-bound). Same
  // answer either way; the crossover measured on the 2-core VM (1 MB L2,
  // 32 MB L3) lies between 7 MB (50 nodes) and 107 MB (100 nodes).
  std::int64_t grouped_kernel_max_table_bytes = 32 << 20;

  PruningOptions pruning;

  // Normalisation of ψ (see PsiNormalization).
  PsiNormalization psi_normalization = PsiNormalization::kProduct;

  Status Validate() const;
};

}  // namespace roomcat::matching

#endif  // ROOMCAT_CORE_MATCHING_MATCHING_OPTIONS_H_
