#ifndef ROOMCAT_CORE_BASELINES_HOC_DESCRIPTOR_H_
#define ROOMCAT_CORE_BASELINES_HOC_DESCRIPTOR_H_

// The Histogram of Compositions (HoC, Uršič et al. 2013; paper §7.1.7): the
// layer-3 parts of one scan (SPEC §4) counted per part type in the cells of
// a rigid grid laid around the sensor, in the sensor frame (x ahead, y left).
// A room is described by the mean and the standard deviation, dimension by
// dimension, of the histograms of its scans.

#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/laser/vocabulary.h"

namespace roomcat::baselines {

struct HocGridOptions {
  double half_extent = 4.0;  // m; the grid covers [−e, e]² around the sensor
  int cells_per_side = 4;    // cells along each axis (4 → 2 m cells)
  // A part beyond the grid counts in the nearest border cell (else dropped).
  bool clamp_outside = true;
  std::string normalization =
      "none";  // none: counts; l1: each scan's histogram sums to 1

  Status Validate() const;
};

// Cells × types: the length of one scan's histogram.
int HocDimension(int layer3_types, const HocGridOptions& grid);

// Index of the cell holding point (x, y), or −1 when outside and not clamped.
int HocCell(double x, double y, const HocGridOptions& grid);

// One scan's histogram: entry cell · layer3_types + type, counting the
// parsed layer-3 parts.
std::vector<float> ScanHistogram(const laser::ParsedScan& parsed,
                                 int layer3_types, const HocGridOptions& grid);

// [mean, std] of equally long histograms (population std); empty input → {}.
std::vector<float> MeanStdDescriptor(
    const std::vector<std::vector<float>>& histograms);

}  // namespace roomcat::baselines

#endif  // ROOMCAT_CORE_BASELINES_HOC_DESCRIPTOR_H_
