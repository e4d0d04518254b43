// Vision pipeline benchmarks (issue 7; SPEC §8): ms per image for
// proposals, filtering and features (built-in descriptor and the real CNN),
// and regions per image before / after filtering. One core: OpenCV's own
// thread pool is limited to one thread. Figures: tests/bench/RESULTS.md.
//
// Images: 12 Places365 photos (2 per class) from ../shared/data when
// present, else seeded synthetic pictures (figures then say so).

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/vision/feature_extractor.h"
#include "core/vision/region_filter.h"
#include "core/vision/selective_search.h"
#include "core/vision/vision_parts.h"

namespace roomcat::vision {
namespace {

namespace fs = std::filesystem;

fs::path SharedData() {
  if (const char* env = std::getenv("ROOMCAT_SHARED_DATA")) return env;
  return fs::path(ROOMCAT_SOURCE_DIR) / ".." / "shared" / "data";
}

cv::Mat Synthetic(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> c(0, 255), p(0, 255);
  cv::Mat m(192, 256, CV_8UC3, cv::Scalar(c(rng), c(rng), c(rng)));
  for (int i = 0; i < 15; ++i) {
    cv::rectangle(
        m, cv::Rect(p(rng), p(rng) % 192, 20 + p(rng) / 2, 20 + p(rng) / 3),
        cv::Scalar(c(rng), c(rng), c(rng)), cv::FILLED);
  }
  cv::Mat noise(m.size(), CV_8UC3);
  cv::randu(noise, 0, 16);
  return m + noise;
}

// Resized to width 500, as the pipeline does.
const std::vector<cv::Mat>& Images() {
  static const std::vector<cv::Mat> images = [] {
    std::vector<cv::Mat> out;
    const fs::path places = SharedData() / "places365" / "train";
    for (const char* cls : {"living_room", "entrance_hall", "bathroom",
                            "kitchen", "bedroom", "dining_room"}) {
      for (const char* file : {"00000001.jpg", "00000002.jpg"}) {
        const cv::Mat m = cv::imread((places / cls / file).string());
        if (!m.empty()) out.push_back(ResizeToWidth(m, 500).value());
      }
    }
    if (out.empty()) {
      for (uint32_t s = 1; s <= 12; ++s)
        out.push_back(ResizeToWidth(Synthetic(s), 500).value());
    }
    return out;
  }();
  return images;
}

bool RealImages() {
  return fs::exists(SharedData() / "places365" / "train" / "kitchen" /
                    "00000001.jpg");
}

fs::path YoloDir() { return SharedData() / "models" / "yolo-fastest-1.1"; }

// The CNN configuration of the real-data experiment (see
// docs/experiments/2026-12-13-vision-places365.md).
DnnExtractorOptions YoloOptions(int input) {
  DnnExtractorOptions o;
  o.model_path = (YoloDir() / "yolo-fastest-1.1.weights").string();
  o.config_path = (YoloDir() / "yolo-fastest-1.1.cfg").string();
  o.output_layer = "leaky_105";
  o.input_width = input;
  o.input_height = input;
  o.scale = 1.0 / 255.0;
  o.swap_rb = true;
  o.global_average_pool = true;
  o.l2_normalize = true;
  o.batch_size = 16;
  return o;
}

void SetLabel(benchmark::State& state) {
  state.SetLabel(RealImages() ? "places365" : "synthetic");
}

// arg 0: segmentation width (0 = full 500 px, the paper's setting);
// arg 1: strategy sets (2 = Uijlings fast C+T+S+F and T+S+F, 1 = T+S+F only).
void BM_Proposals(benchmark::State& state) {
  cv::setNumThreads(1);
  SelectiveSearchOptions o;
  o.segmentation_width = static_cast<int>(state.range(0));
  if (state.range(1) == 1)
    o.strategies = {StrategySet{false, true, true, true}};
  const auto& images = Images();
  size_t i = 0;
  double proposals = 0;
  for (auto _ : state) {
    auto boxes = ProposeRegions(images[i++ % images.size()], o);
    proposals += static_cast<double>(boxes->size());
  }
  state.counters["proposals_per_image"] = proposals / state.iterations();
  SetLabel(state);
}
BENCHMARK(BM_Proposals)
    ->Args({0, 2})
    ->Args({250, 2})
    ->Args({250, 1})
    ->Args({200, 2})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(12);

void BM_Filter(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto& images = Images();
  std::vector<std::vector<cv::Rect>> proposals;
  for (const cv::Mat& m : images)
    proposals.push_back(ProposeRegions(m).value());
  size_t i = 0;
  double before = 0, after = 0;
  for (auto _ : state) {
    const size_t k = i++ % images.size();
    auto kept = FilterRegions(proposals[k], images[k].size());
    before += static_cast<double>(proposals[k].size());
    after += static_cast<double>(kept->size());
  }
  state.counters["regions_before"] = before / state.iterations();
  state.counters["regions_after"] = after / state.iterations();
  SetLabel(state);
}
BENCHMARK(BM_Filter)->Unit(benchmark::kMillisecond)->Iterations(120);

// Features of the filtered regions of each image. arg: 0 = built-in,
// else the CNN input side (yolo-fastest-1.1, layer leaky_105, GAP).
void BM_Features(benchmark::State& state) {
  cv::setNumThreads(1);
  std::unique_ptr<FeatureExtractor> extractor;
  if (state.range(0) == 0) {
    extractor = CreateBuiltinDescriptor().value();
  } else {
    auto e = CreateDnnFeatureExtractor(
        YoloOptions(static_cast<int>(state.range(0))));
    if (!e.ok()) {
      state.SkipWithError(e.status().ToString().c_str());
      return;
    }
    extractor = std::move(e).value();
  }
  const auto& images = Images();
  std::vector<std::vector<cv::Rect>> regions;
  for (const cv::Mat& m : images) {
    regions.push_back(
        FilterRegions(ProposeRegions(m).value(), m.size()).value());
  }
  size_t i = 0;
  double n = 0;
  for (auto _ : state) {
    const size_t k = i++ % images.size();
    auto f = extractor->Extract(images[k], regions[k]);
    benchmark::DoNotOptimize(f);
    n += static_cast<double>(regions[k].size());
  }
  state.counters["regions_per_image"] = n / state.iterations();
  state.counters["dimension"] = extractor->dimension();
  SetLabel(state);
}
BENCHMARK(BM_Features)
    ->Arg(0)
    ->Arg(224)
    ->Arg(320)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(12);

// The whole pipeline from an encoded 256x256 JPEG: decode, resize to 500,
// proposals, filters, features. arg as in BM_Features.
void BM_Pipeline(benchmark::State& state) {
  cv::setNumThreads(1);
  FeatureExtractorOptions fo;
  if (state.range(0) != 0)
    fo.dnn = YoloOptions(static_cast<int>(state.range(0)));
  auto features = CreateFeatureExtractor(fo);
  if (!features.ok()) {
    state.SkipWithError(features.status().ToString().c_str());
    return;
  }
  auto pipeline = VisionPartExtractor::Create(VisionPipelineOptions{},
                                              std::move(features).value())
                      .value();
  std::vector<std::string> jpegs;
  for (const cv::Mat& m : Images()) {
    cv::Mat small;
    cv::resize(m, small, cv::Size(256, 256));
    std::vector<uchar> buf;
    cv::imencode(".jpg", small, buf);
    jpegs.emplace_back(buf.begin(), buf.end());
  }
  size_t i = 0;
  VisionStageTimes sum, t;
  for (auto _ : state) {
    ImageView view;
    view.format = "jpeg";
    view.data = jpegs[i++ % jpegs.size()];
    auto parts = pipeline.Extract(view, &t);
    benchmark::DoNotOptimize(parts);
    sum.decode_ms += t.decode_ms;
    sum.proposals_ms += t.proposals_ms;
    sum.filter_ms += t.filter_ms;
    sum.features_ms += t.features_ms;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["decode_ms"] = sum.decode_ms / n;
  state.counters["proposals_ms"] = sum.proposals_ms / n;
  state.counters["filter_ms"] = sum.filter_ms / n;
  state.counters["features_ms"] = sum.features_ms / n;
  SetLabel(state);
}
BENCHMARK(BM_Pipeline)
    ->Arg(0)
    ->Arg(224)
    ->Arg(320)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(12);

}  // namespace
}  // namespace roomcat::vision

BENCHMARK_MAIN();
