#include "core/baselines/ml_util.h"

#include <cmath>

namespace roomcat::baselines {

cv::Mat ToMat(const std::vector<std::vector<float>>& rows) {
  if (rows.empty()) return cv::Mat();
  cv::Mat m(static_cast<int>(rows.size()), static_cast<int>(rows[0].size()),
            CV_32F);
  for (int i = 0; i < m.rows; ++i) {
    std::copy(rows[i].begin(), rows[i].end(), m.ptr<float>(i));
  }
  return m;
}

double RawOutputSign(const cv::ml::StatModel& model, const cv::Mat& samples,
                     int raw_flags) {
  cv::Mat labels, raw;
  model.predict(samples, labels);
  model.predict(samples, raw, raw_flags);
  int agree = 0, disagree = 0;
  for (int i = 0; i < samples.rows; ++i) {
    const float r = raw.at<float>(i);
    if (r == 0.0f) continue;
    ((r > 0) == (labels.at<float>(i) > 0.5f) ? agree : disagree) += 1;
  }
  return agree >= disagree ? 1.0 : -1.0;
}

Status GuardOpenCv(const std::string& what, const std::function<void()>& fn) {
  try {
    fn();
  } catch (const cv::Exception& e) {
    return InternalError(what + ": OpenCV: " + e.what());
  }
  return Status::Ok();
}

}  // namespace roomcat::baselines
