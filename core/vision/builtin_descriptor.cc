#include "core/vision/builtin_descriptor.h"

#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/common/options.h"
#include "core/vision/color_convert.h"
#include "core/vision/feature_extractor.h"

namespace roomcat::vision {
namespace {

// Rotation-invariant uniform LBP with 8 neighbours has P + 2 = 10 codes.
constexpr int kLbpNeighbours = 8;
constexpr int kLbpCodes = kLbpNeighbours + 2;
// Lab mean and standard deviation per channel.
constexpr int kLabStats = 6;
// The mean gradient magnitude.
constexpr int kGradientStats = 1;
// 8-bit Lab and gradients are mapped to about [0, 1] by these.
constexpr float kByteRange = 255.0f;
constexpr float kMaxSobelMagnitude = 4.0f * 255.0f * 1.4142136f;

// L1-normalize `h`, take square roots (Hellinger), multiply by `weight`.
void HellingerNormalize(float* h, int n, double weight) {
  const float sum = std::accumulate(h, h + n, 0.0f);
  for (int i = 0; i < n; ++i) {
    h[i] =
        static_cast<float>(weight) * (sum > 0 ? std::sqrt(h[i] / sum) : 0.0f);
  }
}

// riu2 code of a 3x3 neighbourhood: the number of set bits when the circular
// pattern has at most two 0/1 transitions, else P + 1.
int LbpCode(const cv::Mat& gray, int y, int x) {
  static constexpr int kDy[kLbpNeighbours] = {-1, -1, -1, 0, 1, 1, 1, 0};
  static constexpr int kDx[kLbpNeighbours] = {-1, 0, 1, 1, 1, 0, -1, -1};
  const uint8_t c = gray.at<uint8_t>(y, x);
  int bits[kLbpNeighbours];
  int ones = 0;
  for (int i = 0; i < kLbpNeighbours; ++i) {
    bits[i] = gray.at<uint8_t>(y + kDy[i], x + kDx[i]) >= c ? 1 : 0;
    ones += bits[i];
  }
  int transitions = 0;
  for (int i = 0; i < kLbpNeighbours; ++i) {
    transitions += bits[i] != bits[(i + 1) % kLbpNeighbours];
  }
  return transitions <= 2 ? ones : kLbpNeighbours + 1;
}

class BuiltinDescriptor final : public FeatureExtractor {
 public:
  explicit BuiltinDescriptor(const BuiltinDescriptorOptions& options)
      : options_(options) {
    hs_bins_ = options.hue_bins * options.saturation_bins;
    gradient_bins_ = options.gradient_cells * options.gradient_cells *
                     options.orientation_bins;
    dimension_ = hs_bins_ + options.value_bins + kLabStats + kLbpCodes +
                 gradient_bins_ + kGradientStats;
  }

  std::string name() const override { return "builtin"; }
  int dimension() const override { return dimension_; }

  Result<FeatureMatrix> Extract(
      const cv::Mat& bgr, const std::vector<cv::Rect>& regions) const override {
    if (bgr.empty() || bgr.type() != CV_8UC3) {
      return InvalidArgumentError(
          "vision.builtin: image must be non-empty 8-bit BGR");
    }
    RC_RETURN_IF_ERROR(CheckRegions(regions, bgr.size()));
    FeatureMatrix features(static_cast<Eigen::Index>(regions.size()),
                           dimension_);
    for (size_t i = 0; i < regions.size(); ++i) {
      cv::Mat patch;
      cv::resize(bgr(regions[i]), patch,
                 cv::Size(options_.patch_size, options_.patch_size), 0, 0,
                 cv::INTER_AREA);
      Describe(patch, features.row(static_cast<Eigen::Index>(i)).data());
    }
    return features;
  }

 private:
  void Describe(const cv::Mat& patch, float* out) const {
    std::fill(out, out + dimension_, 0.0f);
    float* hs = out;
    float* value = hs + hs_bins_;
    float* lab_stats = value + options_.value_bins;
    float* lbp = lab_stats + kLabStats;
    float* gradient = lbp + kLbpCodes;
    float* gradient_stats = gradient + gradient_bins_;

    // Colour: OpenCV 8-bit HSV has H in [0, 180), S and V in [0, 256).
    cv::Mat hsv, lab, gray;
    ConvertColor(patch, hsv, cv::COLOR_BGR2HSV);
    ConvertColor(patch, lab, cv::COLOR_BGR2Lab);
    ConvertColor(patch, gray, cv::COLOR_BGR2GRAY);
    for (int y = 0; y < hsv.rows; ++y) {
      for (int x = 0; x < hsv.cols; ++x) {
        const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
        const int h =
            std::min(options_.hue_bins - 1, p[0] * options_.hue_bins / 180);
        const int s = std::min(options_.saturation_bins - 1,
                               p[1] * options_.saturation_bins / 256);
        const int v =
            std::min(options_.value_bins - 1, p[2] * options_.value_bins / 256);
        hs[h * options_.saturation_bins + s] += 1;
        value[v] += 1;
      }
    }
    HellingerNormalize(hs, hs_bins_, options_.color_weight);
    HellingerNormalize(value, options_.value_bins, options_.color_weight);
    cv::Scalar mean, stddev;
    cv::meanStdDev(lab, mean, stddev);
    for (int c = 0; c < 3; ++c) {
      lab_stats[c] =
          static_cast<float>(options_.color_weight * mean[c] / kByteRange);
      lab_stats[3 + c] =
          static_cast<float>(options_.color_weight * stddev[c] / kByteRange);
    }

    // Texture.
    for (int y = 1; y + 1 < gray.rows; ++y) {
      for (int x = 1; x + 1 < gray.cols; ++x) lbp[LbpCode(gray, y, x)] += 1;
    }
    HellingerNormalize(lbp, kLbpCodes, options_.texture_weight);

    // Gradients: unsigned orientation, magnitude-weighted, per cell.
    cv::Mat gx, gy;
    cv::Sobel(gray, gx, CV_32F, 1, 0);
    cv::Sobel(gray, gy, CV_32F, 0, 1);
    const int cells = options_.gradient_cells;
    const int bins = options_.orientation_bins;
    double magnitude_sum = 0;
    for (int y = 0; y < gray.rows; ++y) {
      for (int x = 0; x < gray.cols; ++x) {
        const float dx = gx.at<float>(y, x);
        const float dy = gy.at<float>(y, x);
        const float m = std::sqrt(dx * dx + dy * dy);
        magnitude_sum += m;
        double angle = std::atan2(dy, dx);
        if (angle < 0) angle += M_PI;
        const int bin =
            std::min(bins - 1, static_cast<int>(angle / M_PI * bins));
        const int cy = std::min(cells - 1, y * cells / gray.rows);
        const int cx = std::min(cells - 1, x * cells / gray.cols);
        gradient[(cy * cells + cx) * bins + bin] += m;
      }
    }
    for (int c = 0; c < cells * cells; ++c) {
      HellingerNormalize(gradient + c * bins, bins,
                         options_.gradient_weight / cells);
    }
    gradient_stats[0] =
        static_cast<float>(options_.gradient_weight * magnitude_sum /
                           (gray.total() * kMaxSobelMagnitude));

    if (options_.l2_normalize) {
      Eigen::Map<Eigen::VectorXf> v(out, dimension_);
      const float norm = v.norm();
      if (norm > 0) v /= norm;
    }
  }

  const BuiltinDescriptorOptions options_;
  int hs_bins_ = 0;
  int gradient_bins_ = 0;
  int dimension_ = 0;
};

}  // namespace

Status BuiltinDescriptorOptions::Validate() const {
  return FirstError(
      {CheckRange("vision.builtin.patch_size", patch_size, 8, 1024),
       CheckRange("vision.builtin.hue_bins", hue_bins, 1, 180),
       CheckRange("vision.builtin.saturation_bins", saturation_bins, 1, 256),
       CheckRange("vision.builtin.value_bins", value_bins, 1, 256),
       CheckRange("vision.builtin.orientation_bins", orientation_bins, 1, 180),
       CheckRange("vision.builtin.gradient_cells", gradient_cells, 1, 16),
       CheckRange("vision.builtin.color_weight", color_weight, 0, 1e6),
       CheckRange("vision.builtin.texture_weight", texture_weight, 0, 1e6),
       CheckRange("vision.builtin.gradient_weight", gradient_weight, 0, 1e6)});
}

Result<std::unique_ptr<FeatureExtractor>> CreateBuiltinDescriptor(
    const BuiltinDescriptorOptions& options) {
  RC_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<FeatureExtractor>(new BuiltinDescriptor(options));
}

}  // namespace roomcat::vision
