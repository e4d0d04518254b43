#ifndef ROOMCAT_CORE_BASELINES_MOZOS_ADABOOST_H_
#define ROOMCAT_CORE_BASELINES_MOZOS_ADABOOST_H_

// The "mozos-adaboost" baseline (paper §7.1.7, Table 4 "Moz"; Mozos et al.
// 2005): every scan of a room is described by single-scan geometric
// features (core/baselines/scan_features.h) and classified by AdaBoost;
// the room's answer is the (soft) majority vote of its scans.
//
// Multi-class: one-vs-rest, one cv::ml::Boost (decision stumps by default)
// per category present in training — not Mozos' decision list, whose order
// would need its own search (the paper found toilet, corridor, bathroom,
// living room, kitchen). Confidence normalisation: a boosted score F
// estimates ½·log-odds (Friedman, Hastie & Tibshirani 2000), so each
// category's score becomes p_k = σ(score_scale · F_k) and the per-scan
// distribution is p normalised over the trained categories.

#include <memory>
#include <opencv2/ml.hpp>
#include <string>
#include <vector>

#include "core/baselines/room_classifier.h"
#include "core/baselines/scan_features.h"

namespace roomcat::baselines {

struct MozosOptions {
  ScanFeatureOptions features;
  int train_scan_stride = 2;  // every k-th scan of a training room is a sample
  int max_train_scans_per_room =
      30;                       // then at most this many per room (0 = all)
  int predict_scan_stride = 1;  // every k-th scan of a room votes
  std::string boost_type =
      "real";            // discrete | real | logit | gentle (cv::ml::Boost)
  int weak_count = 100;  // weak classifiers per one-vs-rest problem
  int max_depth = 1;     // 1 = decision stumps, as Mozos used
  double weight_trim_rate = 0.95;  // OpenCV's weight trimming (0 = off)
  // Positives and negatives of each one-vs-rest problem weigh the same
  // (one category against five would otherwise learn "never").
  bool balance_classes = true;
  // Each training room weighs the same whatever its number of scans.
  bool weight_rooms_equally = true;
  double score_scale = 2.0;  // p_k = σ(score_scale · F_k); 2 for F ≈ ½ log-odds
  std::string vote =
      "soft";  // soft: mean of scan distributions; hard: share of scan MAPs

  Status Validate() const;
};

Result<std::unique_ptr<RoomClassifier>> MakeMozosAdaBoost(
    const MozosOptions& options = {});

class MozosAdaBoost : public RoomClassifier {
 public:
  explicit MozosAdaBoost(const MozosOptions& options) : options_(options) {}

  std::string Name() const override { return "mozos-adaboost"; }
  Status Train(const std::vector<categorize::TrainingRoom>& rooms,
               const CategorySet& categories, ThreadPool* pool) override;
  Result<std::vector<double>> Predict(
      const sensor::RoomSession& session) const override;

  // The distribution of one scan (nullopt-like empty vector when the scan is
  // unusable). FAILED_PRECONDITION before Train.
  Result<std::vector<double>> PredictScan(const sensor::LaserScan& scan) const;

  // One-vs-rest problems of the last Train that failed with weight trimming
  // and were trained again without it.
  int untrimmed_retries() const { return untrimmed_retries_; }

 private:
  // Per-scan distributions of feature rows (one model call per category
  // for all rows: OpenCV's per-call overhead dominates single rows).
  std::vector<std::vector<double>> ScanDistributions(
      const cv::Mat& features) const;

  MozosOptions options_;
  int num_categories_ = 0;
  std::vector<CategoryId> trained_;             // categories with a model
  std::vector<cv::Ptr<cv::ml::Boost>> models_;  // one per trained_ entry
  std::vector<double> signs_;                   // raw-output sign per model
  int untrimmed_retries_ = 0;
};

}  // namespace roomcat::baselines

#endif  // ROOMCAT_CORE_BASELINES_MOZOS_ADABOOST_H_
