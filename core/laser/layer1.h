#ifndef ROOMCAT_CORE_LASER_LAYER1_H_
#define ROOMCAT_CORE_LASER_LAYER1_H_

// sHoP layer 1 (SPEC §4, paper §3.1): a scan becomes contiguous chains of
// points, and chains are cut into fixed-length line fragments fitted by least
// squares. Each fragment carries its interior normal (the side facing the
// sensor) and one of 18 orientation bins of that normal: the fixed 18-part
// layer-1 dictionary.

#include <Eigen/Core>
#include <vector>

#include "core/common/status.h"
#include "core/laser/scan_view.h"

namespace roomcat::laser {

struct Layer1Options {
  double chain_break_jump = 0.15;  // m; a larger gap between beams ends a chain
  double fragment_length = 0.10;   // m; chord length of one line fragment
  double fit_support = 0.05;  // m of chain on each side also used by the fit
  int min_points_per_fragment =
      3;                      // fewer points in a fragment's span: skipped
  int orientation_bins = 18;  // bins over 360° of the normal (20° each)
  // docs/spec.md §4.1: a run of at most this many no-return beams inside a
  // contour does not end its chain (0: every no-return ends the chain, the
  // rule before issue 25). The returns either side must still be within
  // chain_break_jump plus the spacing the missing beams would have covered.
  int max_gap_beams = 3;
  // docs/spec.md §4.2: the canonical beam pattern, what the vocabulary is
  // learned and parsed on (SPEC §3's URG-04LX: 682 beams 0.3516° apart,
  // centred on the heading, 5.6 m). A scan of another geometry (step more
  // than 2 % off, a field of view more than 1° wider on a side, or a longer
  // range_max) is resampled to it before layer 1; any other scan is used as
  // it is.
  bool resample = true;
  int canonical_beams = 682;
  double canonical_angle_increment = 0.0061359231515425;  // rad
  double canonical_range_max = 5.6;                         // m
  Status Validate() const;
};

// A scan resampled to the canonical beam pattern (ResampleToCanonical).
struct CanonicalScan {
  std::vector<float> ranges;
  ScanView view;  // over `ranges`; rebuilt by ResampleToCanonical
};

// Whether `scan` differs from the canonical pattern of `options`.
bool NeedsResampling(const ScanView& scan, const Layer1Options& options);

// docs/spec.md §4.2: beam k of the canonical pattern at angle θ_k gets the
// range interpolated linearly between the two source beams around θ_k when
// both return and differ by at most chain_break_jump; otherwise the nearer
// source beam's range when it returns; otherwise no return. Angles outside
// the source's field of view, and ranges beyond canonical_range_max, are no
// returns. `out` is reused between calls.
void ResampleToCanonical(const ScanView& scan, const Layer1Options& options,
                         CanonicalScan* out);

struct Fragment {
  Eigen::Vector2d midpoint = Eigen::Vector2d::Zero();  // metres, scan frame
  Eigen::Vector2d direction =
      Eigen::Vector2d::UnitX();                       // unit, along the chain
  Eigen::Vector2d normal = Eigen::Vector2d::UnitY();  // unit, toward the sensor
  double length =
      0.0;  // nominal fragment length (Layer1Options::fragment_length)
  int orientation_bin = 0;  // normal's bin in [0, orientation_bins)
  int chain = 0;            // index of the chain it was cut from
  int index_in_chain = 0;  // position along that chain (consecutive = adjacent)
};

// Layer-1 parts of one scan, ordered by chain then position along the chain.
Result<std::vector<Fragment>> ExtractLayer1(const ScanView& scan,
                                            const Layer1Options& options = {});

// Quantizes a unit normal's direction into [0, bins): bin k covers
// [k·360°/bins, (k+1)·360°/bins) measured counter-clockwise from +x.
int OrientationBin(const Eigen::Vector2d& normal, int bins);

// The signed turning angle from fragment a to the next fragment b along a
// contour, positive when the contour bends toward the interior (the side the
// normals face: a room corner seen from inside) and negative when it bends
// away (a convex box corner). Independent of traversal direction.
double InteriorTurn(const Eigen::Vector2d& dir_a,
                    const Eigen::Vector2d& normal_a,
                    const Eigen::Vector2d& dir_b);

// SPEC §4: η = Σ signed interior turns between consecutive sub-parts / π,
// clamped to [−1, 1]. `fragments` are consecutive along one contour.
double Curvature(const std::vector<const Fragment*>& fragments);

}  // namespace roomcat::laser

#endif  // ROOMCAT_CORE_LASER_LAYER1_H_
