#include "core/baselines/hoc_descriptor.h"

#include <gtest/gtest.h>

namespace roomcat::baselines {
namespace {

laser::Layer3Part Part(int type, double x, double y) {
  laser::Layer3Part p;
  p.type = type;
  p.position = {x, y};
  return p;
}

TEST(HocDescriptorTest, CellsCoverTheGridRowMajorAndClampOutside) {
  HocGridOptions g;  // [-4, 4]², 4 × 4 cells of 2 m
  EXPECT_EQ(HocCell(-3.9, -3.9, g), 0);
  EXPECT_EQ(HocCell(0.5, -3.9, g), 2);
  EXPECT_EQ(HocCell(0.5, 0.5, g), 2 * 4 + 2);
  EXPECT_EQ(HocCell(9.0, 9.0, g), 15);  // clamped into the corner
  g.clamp_outside = false;
  EXPECT_EQ(HocCell(9.0, 0.0, g), -1);
}

TEST(HocDescriptorTest, CountsPartsPerCellAndType) {
  laser::ParsedScan parsed;
  parsed.layer3 = {Part(0, 0.5, 0.5), Part(0, 0.6, 0.4), Part(2, -3.0, -3.0)};
  HocGridOptions g;
  const auto h = ScanHistogram(parsed, 3, g);
  ASSERT_EQ(h.size(), static_cast<std::size_t>(16 * 3));
  EXPECT_EQ(h[10 * 3 + 0], 2.0f);
  EXPECT_EQ(h[0 * 3 + 2], 1.0f);
  float sum = 0;
  for (float v : h) sum += v;
  EXPECT_EQ(sum, 3.0f);
  g.normalization = "l1";
  const auto n = ScanHistogram(parsed, 3, g);
  EXPECT_FLOAT_EQ(n[10 * 3 + 0], 2.0f / 3.0f);
}

TEST(HocDescriptorTest, RoomDescriptorIsMeanThenStd) {
  const auto d = MeanStdDescriptor({{1.0f, 0.0f}, {3.0f, 0.0f}});
  ASSERT_EQ(d.size(), 4u);
  EXPECT_FLOAT_EQ(d[0], 2.0f);
  EXPECT_FLOAT_EQ(d[1], 0.0f);
  EXPECT_FLOAT_EQ(d[2], 1.0f);
  EXPECT_FLOAT_EQ(d[3], 0.0f);
  EXPECT_TRUE(MeanStdDescriptor({}).empty());
}

TEST(HocDescriptorTest, RejectsBadGrid) {
  HocGridOptions g;
  g.cells_per_side = 0;
  EXPECT_EQ(g.Validate().code(), StatusCode::kInvalidArgument);
  g = {};
  g.normalization = "l2";
  EXPECT_NE(g.Validate().message().find("normalization"), std::string::npos);
}

}  // namespace
}  // namespace roomcat::baselines
