#ifndef ROOMCAT_CORE_VISION_COLOR_CONVERT_H_
#define ROOMCAT_CORE_VISION_COLOR_CONVERT_H_

// cv::cvtColor for calls that may run on several threads at once.
//
// OpenCV 4.6 fills its Lab/Luv lookup tables on the first such conversion
// behind a plain `static bool initialized` (imgproc/src/color_lab.cpp), so
// concurrent first calls race: each thread builds and publishes its own
// tables and all but the last are leaked (LeakSanitizer: 9.4 MB per process
// in the trainer tests, allocated under cvtBGRtoLab from pool threads).
// ConvertColor makes the first conversion of each lazily-tabled kind once,
// single-threaded, before any real one.

#include <opencv2/core.hpp>

namespace roomcat::vision {

// cv::cvtColor(src, dst, code) after OpenCV's colour tables are built.
void ConvertColor(const cv::Mat& src, cv::Mat& dst, int code);

}  // namespace roomcat::vision

#endif  // ROOMCAT_CORE_VISION_COLOR_CONVERT_H_
