#include "core/baselines/hoc_descriptor.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/common/options.h"

namespace roomcat::baselines {

Status HocGridOptions::Validate() const {
  RC_RETURN_IF_ERROR(CheckPositive("hoc.grid.half_extent", half_extent));
  if (cells_per_side < 1) {
    return InvalidArgumentError("hoc.grid.cells_per_side must be >= 1, got " +
                                std::to_string(cells_per_side));
  }
  if (normalization != "none" && normalization != "l1") {
    return InvalidArgumentError(
        "hoc.grid.normalization must be none or l1, got '" + normalization +
        "'");
  }
  return Status::Ok();
}

int HocDimension(int layer3_types, const HocGridOptions& grid) {
  return grid.cells_per_side * grid.cells_per_side * layer3_types;
}

int HocCell(double x, double y, const HocGridOptions& grid) {
  const int n = grid.cells_per_side;
  const double cell = 2.0 * grid.half_extent / n;
  int cx = static_cast<int>(std::floor((x + grid.half_extent) / cell));
  int cy = static_cast<int>(std::floor((y + grid.half_extent) / cell));
  const bool inside = cx >= 0 && cx < n && cy >= 0 && cy < n;
  if (!inside && !grid.clamp_outside) return -1;
  cx = std::clamp(cx, 0, n - 1);
  cy = std::clamp(cy, 0, n - 1);
  return cy * n + cx;
}

std::vector<float> ScanHistogram(const laser::ParsedScan& parsed,
                                 int layer3_types, const HocGridOptions& grid) {
  std::vector<float> h(HocDimension(layer3_types, grid), 0.0f);
  for (const laser::Layer3Part& part : parsed.layer3) {
    if (part.type < 0 || part.type >= layer3_types) continue;
    const int cell = HocCell(part.position.x(), part.position.y(), grid);
    if (cell < 0) continue;
    h[static_cast<std::size_t>(cell) * layer3_types + part.type] += 1.0f;
  }
  if (grid.normalization == "l1") {
    const float sum = std::accumulate(h.begin(), h.end(), 0.0f);
    if (sum > 0) {
      for (float& v : h) v /= sum;
    }
  }
  return h;
}

std::vector<float> MeanStdDescriptor(
    const std::vector<std::vector<float>>& histograms) {
  if (histograms.empty()) return {};
  const std::size_t d = histograms[0].size();
  std::vector<double> mean(d, 0.0), sq(d, 0.0);
  for (const auto& h : histograms) {
    for (std::size_t i = 0; i < d; ++i) mean[i] += h[i];
  }
  for (double& m : mean) m /= static_cast<double>(histograms.size());
  for (const auto& h : histograms) {
    for (std::size_t i = 0; i < d; ++i)
      sq[i] += (h[i] - mean[i]) * (h[i] - mean[i]);
  }
  std::vector<float> out(2 * d);
  for (std::size_t i = 0; i < d; ++i) {
    out[i] = static_cast<float>(mean[i]);
    out[d + i] = static_cast<float>(
        std::sqrt(sq[i] / static_cast<double>(histograms.size())));
  }
  return out;
}

}  // namespace roomcat::baselines
