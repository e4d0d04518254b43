#ifndef ROOMCAT_CORE_BASELINES_HOC_SVM_H_
#define ROOMCAT_CORE_BASELINES_HOC_SVM_H_

// The "hoc-svm" baseline (paper §7.1.7, Table 4 "HoC"; Uršič et al. 2013):
// the layer-3 part vocabulary is learned, unsupervised, from the training
// rooms' scans inside Train (never from the room being predicted); each
// scan becomes a HoC (core/baselines/hoc_descriptor.h); a room is the mean
// and std of its scans' HoCs; a linear SVM classifies rooms.
//
// Multi-class: one-vs-rest cv::ml::SVM (C_SVC, LINEAR) per category present
// in training, features standardised on the training rooms, classes
// balanced by weight, C chosen by cv_folds-fold cross-validation on the
// training rooms (the paper used 4 folds). Probabilities: softmax of the
// one-vs-rest decision values f_k / softmax_temperature (not Platt scaling:
// with one room per sample there are too few rooms to fit it).

#include <memory>
#include <opencv2/ml.hpp>
#include <string>
#include <vector>

#include "core/baselines/hoc_descriptor.h"
#include "core/baselines/room_classifier.h"
#include "core/laser/vocabulary.h"

namespace roomcat::baselines {

struct HocOptions {
  laser::VocabularyOptions
      vocabulary;  // layers 1–3 (SPEC §4: 30 layer-3 types)
  int vocabulary_scan_stride =
      5;  // every k-th training scan teaches the vocabulary
  int max_vocabulary_scans_per_room =
      40;  // then at most this many per room (0 = all)
  HocGridOptions grid;
  int scan_stride =
      3;  // every k-th scan of a room gets a HoC (train and predict)
  int max_scans_per_room = 150;  // then at most this many (0 = all)
  int min_parts_per_scan = 1;    // scans with fewer layer-3 parts are skipped
  int cv_folds = 4;  // C by k-fold CV on the training rooms; 0 or 1 = fixed_c
  double c_min = 1e-3;  // CV grid of C: c_min · c_step^k < c_max
  double c_max = 1e3;
  double c_step = 10.0;
  double fixed_c =
      1.0;  // C when CV is off or a category has fewer rooms than folds
  double softmax_temperature = 1.0;  // P_k ∝ exp(f_k / T)

  Status Validate() const;
};

Result<std::unique_ptr<RoomClassifier>> MakeHocSvm(
    const HocOptions& options = {});

class HocSvm : public RoomClassifier {
 public:
  explicit HocSvm(const HocOptions& options) : options_(options) {}

  std::string Name() const override { return "hoc-svm"; }
  Status Train(const std::vector<categorize::TrainingRoom>& rooms,
               const CategorySet& categories, ThreadPool* pool) override;
  Result<std::vector<double>> Predict(
      const sensor::RoomSession& session) const override;

  // The room descriptor [mean, std] of a session's scan HoCs under the
  // learned vocabulary; empty when no scan is usable. FAILED_PRECONDITION
  // before Train.
  Result<std::vector<float>> Describe(const sensor::RoomSession& session) const;
  const laser::Vocabulary& vocabulary() const { return vocabulary_; }

 private:
  Result<std::vector<float>> DescribeWith(
      const laser::Vocabulary& vocabulary,
      const sensor::RoomSession& session) const;

  HocOptions options_;
  laser::Vocabulary vocabulary_;
  int num_categories_ = 0;
  std::vector<CategoryId> trained_;
  std::vector<float> mean_, inv_std_;         // standardisation of descriptors
  std::vector<cv::Ptr<cv::ml::SVM>> models_;  // one per trained_ entry
  std::vector<double> signs_;
  std::vector<double> chosen_c_;
};

}  // namespace roomcat::baselines

#endif  // ROOMCAT_CORE_BASELINES_HOC_SVM_H_
