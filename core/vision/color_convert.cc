#include "core/vision/color_convert.h"

#include <mutex>

#include <opencv2/imgproc.hpp>

namespace roomcat::vision {

void ConvertColor(const cv::Mat& src, cv::Mat& dst, int code) {
  static std::once_flag tables;
  std::call_once(tables, [] {
    // One pixel each of 8-bit and float input: the integer and the float
    // paths have tables of their own.
    const cv::Mat pixel_u8(1, 1, CV_8UC3, cv::Scalar(128, 64, 32));
    const cv::Mat pixel_f32(1, 1, CV_32FC3, cv::Scalar(0.5, 0.25, 0.125));
    cv::Mat out;
    for (const cv::Mat* px : {&pixel_u8, &pixel_f32}) {
      for (int c : {cv::COLOR_BGR2Lab, cv::COLOR_BGR2Luv, cv::COLOR_BGR2HSV}) {
        cv::cvtColor(*px, out, c);
      }
    }
  });
  cv::cvtColor(src, dst, code);
}

}  // namespace roomcat::vision
