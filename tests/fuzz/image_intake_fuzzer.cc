// libFuzzer target: image intake (core/vision/image_intake.h), the first
// thing the vision path does with a robot's bytes. The first input byte picks
// an encoded format or a raw encoding and sizes; the rest is the payload.

#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/vision/image_intake.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roomcat::vision;
  if (size < 4) return 0;
  static constexpr std::string_view kFormats[] = {"jpeg", "png", "jpg", "gif"};
  static constexpr std::string_view kEncodings[] = {"rgb8", "bgr8", "mono8", "rgba8", "bgra8",
                                                    "16UC1"};
  ImageIntakeOptions options;
  options.max_pixels = 4'000'000;  // keep each run small; the limit path is still taken
  ImageView view;
  const uint8_t mode = data[0];
  view.data = std::string_view(reinterpret_cast<const char*>(data + 4), size - 4);
  if (mode & 1) {
    view.format = kFormats[(mode >> 1) % 4];
  } else {
    view.encoding = kEncodings[(mode >> 1) % 6];
    view.width = data[1] % 64 - 2;   // small sizes, including 0 and negatives
    view.height = data[2] % 64 - 2;
    view.step = data[3] % 200 - 2;
  }
  auto bgr = DecodeToBgr(view, options);
  if (bgr.ok() && (bgr->type() != CV_8UC3 || bgr->empty())) std::abort();  // documented layout
  return 0;
}
