#include "core/matching/matching_options.h"

#include <string>

#include "core/common/options.h"

namespace roomcat::matching {
namespace {

Status CheckAtLeast(const char* field, std::int64_t value, std::int64_t lo) {
  if (value < lo) {
    return InvalidArgumentError(std::string(field) +
                                " must be >= " + std::to_string(lo) + ", got " +
                                std::to_string(value));
  }
  return Status::Ok();
}

}  // namespace

Status PruningOptions::Validate() const {
  return FirstError({
      CheckAtLeast("matching.pruning.max_exact_table_entries",
                   max_exact_table_entries, 1),
      CheckAtLeast("matching.pruning.candidates_per_node", candidates_per_node,
                   1),
      CheckAtLeast("matching.pruning.angle_bins", angle_bins, 1),
      CheckAtLeast("matching.pruning.log_distance_bins", log_distance_bins, 1),
      CheckPositive("matching.pruning.min_distance", min_distance),
      max_distance > min_distance
          ? Status::Ok()
          : InvalidArgumentError(
                "matching.pruning.max_distance must be > min_distance, got " +
                FormatOptionValue(max_distance)),
  });
}

const char* PsiNormalizationName(PsiNormalization n) {
  switch (n) {
    case PsiNormalization::kProduct:
      return "product";
    case PsiNormalization::kMinSquared:
      return "min";
  }
  return "?";
}

Result<PsiNormalization> ParsePsiNormalization(std::string_view name) {
  for (PsiNormalization n :
       {PsiNormalization::kProduct, PsiNormalization::kMinSquared}) {
    if (name == PsiNormalizationName(n)) return n;
  }
  return InvalidArgumentError(
      "matching.psi_normalization must be product or min, got '" +
      std::string(name) + "'");
}

Status MatchingOptions::Validate() const {
  const int norm = static_cast<int>(psi_normalization);
  return FirstError({
      norm >= 0 && norm <= static_cast<int>(PsiNormalization::kMinSquared)
          ? Status::Ok()
          : InvalidArgumentError("matching.psi_normalization is not a known "
                                 "normalisation: " +
                                 std::to_string(norm)),
      CheckPositive("matching.sigma_eta", sigma_eta),
      CheckPositive("matching.sigma_d", sigma_d),
      CheckPositive("matching.sigma_alpha", sigma_alpha),
      CheckRange("matching.merge_radius", merge_radius, 0.0, 1e6),
      CheckAtLeast("matching.power_max_iterations", power_max_iterations, 1),
      CheckPositive("matching.power_tolerance", power_tolerance),
      CheckAtLeast("matching.ipfp_max_iterations", ipfp_max_iterations, 1),
      CheckPositive("matching.ipfp_tolerance", ipfp_tolerance),
      CheckAtLeast("matching.max_dense_entries", max_dense_entries, 1),
      CheckAtLeast("matching.max_retained_table_bytes",
                   max_retained_table_bytes, 0),
      CheckAtLeast("matching.grouped_kernel_max_table_bytes",
                   grouped_kernel_max_table_bytes, 0),
      pruning.Validate(),
  });
}

}  // namespace roomcat::matching
