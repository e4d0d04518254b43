#include "core/vision/selective_search.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>
#include <string>
#include <tuple>

#include "core/common/options.h"
#include "core/vision/color_convert.h"

namespace roomcat::vision {
namespace seg = cv::ximgproc::segmentation;
namespace {

cv::Mat ToColorSpace(const cv::Mat& bgr, SegmentationColorSpace space) {
  cv::Mat out;
  switch (space) {
    case SegmentationColorSpace::kHsv:
      ConvertColor(bgr, out, cv::COLOR_BGR2HSV);
      break;
    case SegmentationColorSpace::kLab:
      ConvertColor(bgr, out, cv::COLOR_BGR2Lab);
      break;
    case SegmentationColorSpace::kGray:
      ConvertColor(bgr, out, cv::COLOR_BGR2GRAY);
      break;
    case SegmentationColorSpace::kRgb:
      ConvertColor(bgr, out, cv::COLOR_BGR2RGB);
      break;
  }
  return out;
}

cv::Ptr<seg::SelectiveSearchSegmentationStrategy> MakeStrategy(
    const StrategySet& set) {
  auto multiple = seg::createSelectiveSearchSegmentationStrategyMultiple();
  if (set.color)
    multiple->addStrategy(seg::createSelectiveSearchSegmentationStrategyColor(),
                          1);
  if (set.texture) {
    multiple->addStrategy(
        seg::createSelectiveSearchSegmentationStrategyTexture(), 1);
  }
  if (set.size)
    multiple->addStrategy(seg::createSelectiveSearchSegmentationStrategySize(),
                          1);
  if (set.fill)
    multiple->addStrategy(seg::createSelectiveSearchSegmentationStrategyFill(),
                          1);
  return multiple;
}

// Pads `image` (replicating the border) so that its short side is at least
// `min_side` and its aspect ratio at most `max_ratio`. The original sits at
// the top-left corner.
cv::Mat PadForSegmentation(const cv::Mat& image, double max_ratio,
                           int min_side) {
  int w = std::max(image.cols, min_side);
  int h = std::max(image.rows, min_side);
  if (w > max_ratio * h) h = static_cast<int>(std::ceil(w / max_ratio));
  if (h > max_ratio * w) w = static_cast<int>(std::ceil(h / max_ratio));
  if (w == image.cols && h == image.rows) return image;
  cv::Mat padded;
  cv::copyMakeBorder(image, padded, 0, h - image.rows, 0, w - image.cols,
                     cv::BORDER_REPLICATE);
  return padded;
}

}  // namespace

Status SelectiveSearchOptions::Validate() const {
  if (color_spaces.empty()) {
    return InvalidArgumentError(
        "vision.proposals.color_spaces must not be empty");
  }
  if (ks.empty())
    return InvalidArgumentError("vision.proposals.ks must not be empty");
  for (int k : ks)
    RC_RETURN_IF_ERROR(CheckPositive("vision.proposals.ks[]", k));
  if (strategies.empty()) {
    return InvalidArgumentError(
        "vision.proposals.strategies must not be empty");
  }
  for (const StrategySet& s : strategies) {
    if (!s.color && !s.texture && !s.size && !s.fill) {
      return InvalidArgumentError(
          "vision.proposals.strategies: a strategy set has no term on");
    }
  }
  return FirstError(
      {CheckRange("vision.proposals.min_size", min_size, 0, 1e9),
       CheckPositive("vision.proposals.sigma", sigma),
       CheckRange("vision.proposals.segmentation_width", segmentation_width, 0,
                  1e5),
       CheckRange("vision.proposals.max_aspect_ratio", max_aspect_ratio, 1,
                  1e3),
       CheckRange("vision.proposals.min_side", min_side, 1, 1e4)});
}

void SortAndDeduplicate(std::vector<cv::Rect>* boxes) {
  auto key = [](const cv::Rect& r) {
    return std::make_tuple(-static_cast<long long>(r.area()), r.y, r.x,
                           r.height, r.width);
  };
  std::sort(
      boxes->begin(), boxes->end(),
      [&](const cv::Rect& a, const cv::Rect& b) { return key(a) < key(b); });
  boxes->erase(std::unique(boxes->begin(), boxes->end()), boxes->end());
}

Result<cv::Mat> ResizeToWidth(const cv::Mat& bgr, int width) {
  if (bgr.empty())
    return InvalidArgumentError("vision: cannot resize an empty image");
  if (width <= 0)
    return InvalidArgumentError("vision: target width must be > 0");
  if (bgr.cols == width) return bgr;
  const int height =
      std::max(1, static_cast<int>(std::lround(static_cast<double>(bgr.rows) *
                                               width / bgr.cols)));
  cv::Mat out;
  cv::resize(bgr, out, cv::Size(width, height), 0, 0,
             width < bgr.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

Result<std::vector<cv::Rect>> ProposeRegions(
    const cv::Mat& bgr, const SelectiveSearchOptions& options) {
  RC_RETURN_IF_ERROR(options.Validate());
  if (bgr.empty())
    return InvalidArgumentError("vision.proposals: image is empty");
  if (bgr.type() != CV_8UC3) {
    return InvalidArgumentError(
        "vision.proposals: image must be 8-bit BGR (CV_8UC3)");
  }
  // Downscale first (speed), then pad (robustness): scale maps segmentation
  // pixels back to the caller's pixels.
  cv::Mat work = bgr;
  double scale = 1.0;
  if (options.segmentation_width > 0 && bgr.cols > options.segmentation_width) {
    RC_ASSIGN_OR_RETURN(work, ResizeToWidth(bgr, options.segmentation_width));
    scale = static_cast<double>(bgr.cols) / work.cols;
  }
  const cv::Size work_size = work.size();
  const cv::Mat padded =
      PadForSegmentation(work, options.max_aspect_ratio, options.min_side);

  std::vector<cv::Rect> raw;
  try {
    auto ss = seg::createSelectiveSearchSegmentation();
    ss->setBaseImage(padded);
    ss->clearImages();
    for (SegmentationColorSpace space : options.color_spaces) {
      ss->addImage(ToColorSpace(padded, space));
    }
    ss->clearGraphSegmentations();
    for (int k : options.ks) {
      const int min_size = options.min_size > 0 ? options.min_size : k;
      ss->addGraphSegmentation(seg::createGraphSegmentation(
          options.sigma, static_cast<float>(k), min_size));
    }
    ss->clearStrategies();
    for (const StrategySet& set : options.strategies)
      ss->addStrategy(MakeStrategy(set));
    ss->process(raw);
  } catch (const cv::Exception& e) {
    return InternalError(
        std::string("vision.proposals: OpenCV selective search failed on a ") +
        std::to_string(padded.cols) + "x" + std::to_string(padded.rows) +
        " image: " + e.what());
  }

  // Back to the caller's frame: clip to the real (unpadded) image, scale up.
  const cv::Rect work_rect(0, 0, work_size.width, work_size.height);
  const cv::Rect full_rect(0, 0, bgr.cols, bgr.rows);
  std::vector<cv::Rect> boxes;
  boxes.reserve(raw.size());
  for (const cv::Rect& r : raw) {
    const cv::Rect clipped = r & work_rect;
    if (clipped.empty()) continue;
    const int x0 = static_cast<int>(std::floor(clipped.x * scale));
    const int y0 = static_cast<int>(std::floor(clipped.y * scale));
    const int x1 =
        static_cast<int>(std::ceil((clipped.x + clipped.width) * scale));
    const int y1 =
        static_cast<int>(std::ceil((clipped.y + clipped.height) * scale));
    const cv::Rect scaled = cv::Rect(x0, y0, x1 - x0, y1 - y0) & full_rect;
    if (!scaled.empty()) boxes.push_back(scaled);
  }
  SortAndDeduplicate(&boxes);
  return boxes;
}

}  // namespace roomcat::vision
