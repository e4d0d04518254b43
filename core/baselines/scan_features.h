#ifndef ROOMCAT_CORE_BASELINES_SCAN_FEATURES_H_
#define ROOMCAT_CORE_BASELINES_SCAN_FEATURES_H_

// Single-scan geometric features after Mozos et al. (2005, 2007), the feature
// set of the "mozos-adaboost" baseline. We implement this subset ("Mozos
// B+P subset, no Fourier descriptors, no line features"):
//   B (raw beams, on the effective ranges below)
//     mean / std of |r_i − r_{i+1}|; the same with each difference clipped
//     at diff_clip; mean / std / kurtosis of r; mean / std of r / max r;
//     number of gaps |r_i − r_{i+1}| > t for each t in gap_thresholds;
//     number of relative gaps min/max(r_i, r_{i+1}) < relative_gap_ratio;
//     Euclidean and angular distance between the beams of the two smallest
//     local minima; and (ours, not Mozos') the fraction of no-return beams.
//   P (the polygon: sensor origin + every beam end point)
//     area, perimeter, area / perimeter, compactness 4πA/P², eccentricity
//     and major/minor axis ratio of the second central moments, mean / std
//     of the vertex distance to the centroid, and the seven Hu invariants.
// Mozos' scans were 360°; ours are 240° (SPEC §3), so the polygon is closed
// through the sensor origin.
//
// No-return beams (SPEC §2) are never points, but the features need a range
// for every beam: a run of at most dropout_run_max no-return beams between
// two returns is a dropout and is interpolated; a longer run, or one at the
// scan's edge, saw nothing within range and counts as range_max (as Mozos
// used the maximum range). A scan with fewer returns than min_return_fraction
// of its beams gives no features.

#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/laser/scan_view.h"

namespace roomcat::baselines {

struct ScanFeatureOptions {
  // No-return runs of at most this many beams between returns are dropouts
  // (interpolated); longer runs are open space (range_max).
  int dropout_run_max = 2;
  // Scans with fewer returns than this fraction of their beams are unusable.
  double min_return_fraction = 0.05;
  // m; beam differences are clipped here for the clipped mean / std.
  double diff_clip = 1.0;
  // m; one gap count per threshold.
  std::vector<double> gap_thresholds = {0.25, 0.5, 1.0, 2.0, 3.0};
  // A relative gap: min(r_i, r_{i+1}) / max(r_i, r_{i+1}) below this.
  double relative_gap_ratio = 0.6;

  Status Validate() const;
};

// Names of the features, in the order ExtractScanFeatures returns them.
std::vector<std::string> ScanFeatureNames(const ScanFeatureOptions& options);

// The range of every beam after the no-return rule above. Empty when the
// scan has too few returns.
std::vector<double> EffectiveRanges(const laser::ScanView& scan,
                                    const ScanFeatureOptions& options);

// The features of one scan, or an empty vector when it is unusable (too few
// returns). INVALID_ARGUMENT for a malformed view.
Result<std::vector<float>> ExtractScanFeatures(
    const laser::ScanView& scan, const ScanFeatureOptions& options);

}  // namespace roomcat::baselines

#endif  // ROOMCAT_CORE_BASELINES_SCAN_FEATURES_H_
