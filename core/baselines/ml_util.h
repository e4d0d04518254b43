#ifndef ROOMCAT_CORE_BASELINES_ML_UTIL_H_
#define ROOMCAT_CORE_BASELINES_ML_UTIL_H_

// Small helpers around OpenCV ml shared by the baselines (internal).

#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <string>
#include <vector>

#include "core/common/status.h"

namespace roomcat::baselines {

// Rows of equal length into a CV_32F matrix (one sample per row).
cv::Mat ToMat(const std::vector<std::vector<float>>& rows);

// OpenCV's sign convention for a binary model's raw output differs between
// models (Boost: positive = the larger label; SVM: positive = the smaller).
// Returns +1 or −1 so that sign · raw > 0 means label 1, measured on the
// model's own predictions of `samples`.
double RawOutputSign(const cv::ml::StatModel& model, const cv::Mat& samples,
                     int raw_flags);

// Runs `fn`, turning an OpenCV exception into INTERNAL naming `what`
// (exceptions never cross the library boundary).
Status GuardOpenCv(const std::string& what, const std::function<void()>& fn);

// The logistic function.
inline double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

}  // namespace roomcat::baselines

#endif  // ROOMCAT_CORE_BASELINES_ML_UTIL_H_
