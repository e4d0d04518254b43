#include "core/vision/dnn_feature_extractor.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "core/vision/feature_extractor.h"
#include "tests/core/vision/synthetic_images.h"
#include "tests/testing/temp_dir.h"
#include "tests/testing/tiny_cnn.h"

namespace roomcat::vision {
namespace {

using ::testing::ElementsAre;
using ::testing::FloatNear;
using ::testing::HasSubstr;

// The network of tests/testing/tiny_cnn.h, on RGB inputs scaled by 1/255.
// conv_1 at one pixel of RGB value (r, g, b) in [0, 1].
float HandOutput(float r, float g, float b) {
  const float c0 = 1 * r + 2 * g + 3 * b + 0.1f;
  const float c1 = -1 * r + 0.5f * g + 0.25f * b - 0.2f;
  return 0.5f * c0 - 2 * c1 + 0.3f;
}

class DnnFeatureExtractorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    roomcat::testing::WriteTinyCnn(dir_.path());
  }

  DnnExtractorOptions Options(const std::string& layer) const {
    DnnExtractorOptions o;
    o.model_path = (dir_ / "tiny.weights").string();
    o.config_path = (dir_ / "tiny.cfg").string();
    o.output_layer = layer;
    o.input_width = 4;
    o.input_height = 4;
    o.scale = 1.0 / 255.0;
    o.swap_rb = true;
    o.global_average_pool = true;
    return o;
  }

  std::unique_ptr<FeatureExtractor> Make(const DnnExtractorOptions& o) const {
    auto e = CreateDnnFeatureExtractor(o);
    EXPECT_TRUE(e.ok()) << e.status().ToString();
    return e.ok() ? std::move(e).value() : nullptr;
  }

  roomcat::testing::TempDir dir_;
};

// BGR (51, 102, 153) is RGB (0.6, 0.4, 0.2) after swap and scaling.
const cv::Scalar kColour(51, 102, 153);

TEST_F(DnnFeatureExtractorTest, ComputesTheHandWorkedOutputOfBothLayers) {
  auto last = Make(Options("conv_1"));
  auto first = Make(Options("conv_0"));
  ASSERT_TRUE(last && first);
  EXPECT_EQ(last->dimension(), 1);
  EXPECT_EQ(first->dimension(), 2);
  const cv::Mat image = testing::UniformImage(8, 8, kColour);
  auto f1 = last->Extract(image, {cv::Rect(0, 0, 8, 8)});
  auto f0 = first->Extract(image, {cv::Rect(2, 2, 4, 4)});
  ASSERT_TRUE(f1.ok() && f0.ok());
  EXPECT_NEAR((*f1)(0, 0), 2.45f, 1e-5);  // 0.5 * 2.1 - 2 * (-0.55) + 0.3
  EXPECT_NEAR((*f0)(0, 0), 2.1f, 1e-5);
  EXPECT_NEAR((*f0)(0, 1), -0.55f, 1e-5);
}

TEST_F(DnnFeatureExtractorTest,
       SubtractsTheMeanInNetworkChannelOrderBeforeScaling) {
  DnnExtractorOptions o = Options("conv_0");
  o.mean = {51.0, 0.0, 0.0};  // R channel after swap_rb: (153 - 51) / 255 = 0.4
  auto e = Make(o);
  ASSERT_TRUE(e);
  auto f =
      e->Extract(testing::UniformImage(4, 4, kColour), {cv::Rect(0, 0, 4, 4)});
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR((*f)(0, 0), 0.4f + 0.8f + 0.6f + 0.1f, 1e-5);
}

TEST_F(DnnFeatureExtractorTest, PoolsOrFlattensASpatialOutput) {
  // Left half red, right half blue, exactly the 4x4 input (no resampling).
  cv::Mat image = testing::UniformImage(4, 4, cv::Scalar(0, 0, 255));
  image(cv::Rect(2, 0, 2, 4)).setTo(cv::Scalar(255, 0, 0));
  const float red = HandOutput(1, 0, 0);   // 3.25
  const float blue = HandOutput(0, 0, 1);  // 1.75
  auto pooled = Make(Options("conv_1"));
  DnnExtractorOptions flat_options = Options("conv_1");
  flat_options.global_average_pool = false;
  auto flat = Make(flat_options);
  ASSERT_TRUE(pooled && flat);
  EXPECT_EQ(flat->dimension(), 16);
  auto p = pooled->Extract(image, {cv::Rect(0, 0, 4, 4)});
  auto q = flat->Extract(image, {cv::Rect(0, 0, 4, 4)});
  ASSERT_TRUE(p.ok() && q.ok());
  EXPECT_NEAR((*p)(0, 0), (red + blue) / 2, 1e-5);
  const std::vector<float> first_row(q->row(0).data(), q->row(0).data() + 4);
  EXPECT_THAT(first_row,
              ElementsAre(FloatNear(red, 1e-5), FloatNear(red, 1e-5),
                          FloatNear(blue, 1e-5), FloatNear(blue, 1e-5)));
}

TEST_F(DnnFeatureExtractorTest, ThreeCropAveragesAndTenCropSums) {
  const cv::Mat image = testing::UniformImage(12, 6, kColour);
  const cv::Rect region(0, 0, 12, 6);
  DnnExtractorOptions o = Options("conv_1");
  o.crop_mode = CropMode::kThreeCrop;
  auto three = Make(o);
  o.crop_mode = CropMode::kTenCrop;
  o.ten_crop_short_side = 5;
  auto ten = Make(o);
  ASSERT_TRUE(three && ten);
  auto f3 = three->Extract(image, {region});
  auto f10 = ten->Extract(image, {region});
  ASSERT_TRUE(f3.ok() && f10.ok());
  EXPECT_NEAR((*f3)(0, 0), 2.45f, 1e-4);
  EXPECT_NEAR((*f10)(0, 0), 10 * 2.45f, 1e-3);
}

TEST_F(DnnFeatureExtractorTest, BatchSizeDoesNotChangeFeatures) {
  const cv::Mat image = testing::SyntheticRoomImage(40, 30, 3);
  const std::vector<cv::Rect> regions = {
      cv::Rect(0, 0, 40, 30), cv::Rect(1, 2, 10, 10), cv::Rect(20, 5, 20, 25),
      cv::Rect(5, 5, 7, 3), cv::Rect(30, 20, 10, 10)};
  DnnExtractorOptions o = Options("conv_0");
  o.batch_size = 2;
  auto small = Make(o);
  o.batch_size = 16;
  auto large = Make(o);
  ASSERT_TRUE(small && large);
  auto a = small->Extract(image, regions);
  auto b = large->Extract(image, regions);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->rows(), 5);
  EXPECT_LT((*a - *b).cwiseAbs().maxCoeff(), 1e-5);
  // Different regions really do give different features.
  EXPECT_GT((a->row(1) - a->row(4)).norm(), 1e-3);
}

TEST_F(DnnFeatureExtractorTest, L2NormalizesWhenAsked) {
  DnnExtractorOptions o = Options("conv_0");
  o.l2_normalize = true;
  auto e = Make(o);
  ASSERT_TRUE(e);
  auto f =
      e->Extract(testing::UniformImage(4, 4, kColour), {cv::Rect(0, 0, 4, 4)});
  ASSERT_TRUE(f.ok());
  const float n = std::hypot(2.1f, -0.55f);
  EXPECT_NEAR((*f)(0, 0), 2.1f / n, 1e-5);
  EXPECT_NEAR((*f)(0, 1), -0.55f / n, 1e-5);
}

TEST_F(DnnFeatureExtractorTest, ReportsMissingFilesUnknownLayersAndBadOptions) {
  DnnExtractorOptions o = Options("fc7");
  auto layer = CreateDnnFeatureExtractor(o);
  ASSERT_FALSE(layer.ok());
  EXPECT_EQ(layer.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(layer.status().message(), HasSubstr("no layer 'fc7'"));
  EXPECT_THAT(layer.status().message(), HasSubstr("conv_1"));

  o = Options("conv_1");
  o.config_path = (dir_ / "missing.cfg").string();
  EXPECT_EQ(CreateDnnFeatureExtractor(o).status().code(),
            StatusCode::kNotFound);
  o = Options("conv_1");
  o.config_path.clear();
  EXPECT_THAT(CreateDnnFeatureExtractor(o).status().message(),
              HasSubstr("config_path"));
  o = Options("conv_1");
  o.model_path = (dir_ / "tiny.bin").string();
  EXPECT_THAT(CreateDnnFeatureExtractor(o).status().message(),
              HasSubstr("cannot infer"));
  o = Options("conv_1");
  o.batch_size = 0;
  EXPECT_THAT(CreateDnnFeatureExtractor(o).status().message(),
              HasSubstr("batch_size"));

  // A weights file that is too short for the network.
  std::ofstream(dir_ / "short.weights", std::ios::binary) << "abc";
  o = Options("conv_1");
  o.model_path = (dir_ / "short.weights").string();
  auto short_weights = CreateDnnFeatureExtractor(o);
  EXPECT_FALSE(short_weights.ok());
}

TEST_F(DnnFeatureExtractorTest, RejectsRegionsOutsideTheImage) {
  auto e = Make(Options("conv_1"));
  ASSERT_TRUE(e);
  auto f =
      e->Extract(testing::UniformImage(4, 4, kColour), {cv::Rect(0, 0, 5, 4)});
  ASSERT_FALSE(f.ok());
  EXPECT_THAT(f.status().message(), HasSubstr("outside"));
}

}  // namespace
}  // namespace roomcat::vision
