#include "core/baselines/hoc_svm.h"

#include <algorithm>
#include <cmath>

#include "core/baselines/ml_util.h"
#include "core/baselines/training_set.h"
#include "core/common/logging.h"
#include "core/common/options.h"
#include "core/laser/scan_view.h"

namespace roomcat::baselines {
namespace {

constexpr int kRawFlags = cv::ml::StatModel::RAW_OUTPUT;
// Standard deviations below this mark a constant dimension (ignored).
constexpr double kConstantDimension = 1e-9;

}  // namespace

Status HocOptions::Validate() const {
  RC_RETURN_IF_ERROR(vocabulary.Validate());
  RC_RETURN_IF_ERROR(grid.Validate());
  if (vocabulary_scan_stride < 1 || scan_stride < 1) {
    return InvalidArgumentError(
        "hoc.vocabulary_scan_stride and hoc.scan_stride must be >= 1");
  }
  if (max_vocabulary_scans_per_room < 0 || max_scans_per_room < 0) {
    return InvalidArgumentError(
        "hoc.max_vocabulary_scans_per_room and hoc.max_scans_per_room must be "
        ">= 0 (0 = all)");
  }
  if (min_parts_per_scan < 1)
    return InvalidArgumentError("hoc.min_parts_per_scan must be >= 1");
  if (cv_folds < 0) return InvalidArgumentError("hoc.cv_folds must be >= 0");
  RC_RETURN_IF_ERROR(CheckPositive("hoc.c_min", c_min));
  RC_RETURN_IF_ERROR(CheckPositive("hoc.c_max", c_max));
  if (!(c_max > c_min))
    return InvalidArgumentError("hoc.c_max must be > hoc.c_min");
  if (!(c_step > 1.0) || !std::isfinite(c_step)) {
    return InvalidArgumentError("hoc.c_step must be > 1, got " +
                                FormatOptionValue(c_step));
  }
  RC_RETURN_IF_ERROR(CheckPositive("hoc.fixed_c", fixed_c));
  return CheckPositive("hoc.softmax_temperature", softmax_temperature);
}

Result<std::unique_ptr<RoomClassifier>> MakeHocSvm(const HocOptions& options) {
  RC_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<RoomClassifier>(std::make_unique<HocSvm>(options));
}

Result<std::vector<float>> HocSvm::DescribeWith(
    const laser::Vocabulary& vocabulary,
    const sensor::RoomSession& session) const {
  const int types = static_cast<int>(vocabulary.layer3().size());
  std::vector<std::vector<float>> histograms;
  for (int i : PickScans(static_cast<int>(session.scans.size()),
                         options_.scan_stride, options_.max_scans_per_room)) {
    const laser::ScanView view = laser::ViewOf(session.scans[i]);
    auto parsed = vocabulary.Parse(view);
    if (!parsed.ok())
      return parsed.status().WithContext("scan " + std::to_string(i));
    if (static_cast<int>(parsed->layer3.size()) < options_.min_parts_per_scan)
      continue;
    histograms.push_back(ScanHistogram(*parsed, types, options_.grid));
  }
  return MeanStdDescriptor(histograms);
}

Result<std::vector<float>> HocSvm::Describe(
    const sensor::RoomSession& session) const {
  if (models_.empty())
    return FailedPreconditionError("hoc-svm: Predict before Train");
  return DescribeWith(vocabulary_, session);
}

Status HocSvm::Train(const std::vector<categorize::TrainingRoom>& rooms,
                     const CategorySet& categories, ThreadPool* pool) {
  RC_RETURN_IF_ERROR(ValidateTrainingRooms(rooms, categories, "hoc-svm"));
  auto log = Logger("core");

  // 1. The part vocabulary, from the training rooms only.
  std::vector<laser::ScanView> views;
  for (const auto& r : rooms) {
    for (int i : PickScans(static_cast<int>(r.session->scans.size()),
                           options_.vocabulary_scan_stride,
                           options_.max_vocabulary_scans_per_room)) {
      views.push_back(laser::ViewOf(r.session->scans[i]));
    }
  }
  if (views.empty())
    return FailedPreconditionError("hoc-svm: the training rooms have no scans");
  RC_ASSIGN_OR_RETURN(
      laser::Vocabulary vocabulary,
      laser::Vocabulary::LearnFromScans(views, options_.vocabulary));
  if (vocabulary.layer3().empty()) {
    return FailedPreconditionError(
        "hoc-svm: the training scans give no layer-3 composition (all "
        "no-return, or no "
        "contour long enough)");
  }

  // 2. Room descriptors, rooms in parallel.
  std::vector<std::vector<float>> descriptors(rooms.size());
  std::vector<Status> status(rooms.size());
  ParallelFor(pool, rooms.size(), [&](std::size_t r) {
    auto d = DescribeWith(vocabulary, *rooms[r].session);
    if (!d.ok()) {
      status[r] = d.status().WithContext("hoc-svm: room '" +
                                         rooms[r].session->session_id + "'");
      return;
    }
    descriptors[r] = std::move(*d);
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);
  std::vector<std::vector<float>> samples;
  std::vector<CategoryId> labels;
  for (std::size_t r = 0; r < rooms.size(); ++r) {
    if (descriptors[r].empty()) continue;
    samples.push_back(std::move(descriptors[r]));
    labels.push_back(rooms[r].category);
  }
  if (samples.size() < rooms.size()) {
    log->warn(
        "hoc-svm: {} training rooms have no scan with layer-3 parts and are "
        "skipped",
        rooms.size() - samples.size());
  }
  RC_ASSIGN_OR_RETURN(std::vector<CategoryId> trained,
                      TrainableCategories(labels, categories, "hoc-svm"));

  // 3. Standardisation on the training rooms.
  const std::size_t dim = samples[0].size();
  std::vector<float> mean(dim, 0.0f), inv_std(dim, 0.0f);
  for (std::size_t d = 0; d < dim; ++d) {
    double m = 0, sq = 0;
    for (const auto& s : samples) m += s[d];
    m /= static_cast<double>(samples.size());
    for (const auto& s : samples) sq += (s[d] - m) * (s[d] - m);
    const double sd = std::sqrt(sq / static_cast<double>(samples.size()));
    mean[d] = static_cast<float>(m);
    inv_std[d] = sd > kConstantDimension ? static_cast<float>(1.0 / sd) : 0.0f;
  }
  for (auto& s : samples) {
    for (std::size_t d = 0; d < dim; ++d) s[d] = (s[d] - mean[d]) * inv_std[d];
  }
  const cv::Mat x = ToMat(samples);

  // 4. One-vs-rest linear SVMs.
  std::vector<cv::Ptr<cv::ml::SVM>> models(trained.size());
  std::vector<double> signs(trained.size(), 1.0),
      chosen_c(trained.size(), options_.fixed_c);
  std::vector<Status> train_status(trained.size());
  ParallelFor(pool, trained.size(), [&](std::size_t k) {
    const CategoryId c = trained[k];
    cv::Mat y(x.rows, 1, CV_32S);
    int positives = 0;
    for (int i = 0; i < x.rows; ++i) {
      y.at<int>(i) = labels[i] == c ? 1 : 0;
      positives += y.at<int>(i);
    }
    const int negatives = x.rows - positives;
    train_status[k] =
        GuardOpenCv("hoc-svm: training '" + categories.name(c) + "'", [&] {
          auto data = cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y);
          auto svm = cv::ml::SVM::create();
          svm->setType(cv::ml::SVM::C_SVC);
          svm->setKernel(cv::ml::SVM::LINEAR);
          svm->setC(options_.fixed_c);
          // Balanced classes: weights inverse to class size (labels 0, 1 in
          // order).
          const cv::Mat class_weights =
              (cv::Mat_<double>(2, 1) << x.rows / (2.0 * negatives),
               x.rows / (2.0 * positives));
          svm->setClassWeights(class_weights);
          svm->setTermCriteria(cv::TermCriteria(
              cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 100000,
              1e-6));
          const bool cross_validate =
              options_.cv_folds >= 2 &&
              std::min(positives, negatives) >= options_.cv_folds;
          bool ok = false;
          if (cross_validate) {
            ok = svm->trainAuto(
                data, options_.cv_folds,
                cv::ml::ParamGrid(options_.c_min, options_.c_max,
                                  options_.c_step),
                cv::ml::SVM::getDefaultGrid(cv::ml::SVM::GAMMA),
                cv::ml::SVM::getDefaultGrid(cv::ml::SVM::P),
                cv::ml::SVM::getDefaultGrid(cv::ml::SVM::NU),
                cv::ml::SVM::getDefaultGrid(cv::ml::SVM::COEF),
                cv::ml::SVM::getDefaultGrid(cv::ml::SVM::DEGREE), true);
          } else {
            ok = svm->train(data);
          }
          if (!ok) throw cv::Exception(0, "train returned false", "", "", 0);
          chosen_c[k] = svm->getC();
          signs[k] = RawOutputSign(*svm, x, kRawFlags);
          models[k] = svm;
        });
  });
  for (const Status& s : train_status) RC_RETURN_IF_ERROR(s);

  vocabulary_ = std::move(vocabulary);
  num_categories_ = categories.size();
  trained_ = std::move(trained);
  mean_ = std::move(mean);
  inv_std_ = std::move(inv_std);
  models_ = std::move(models);
  signs_ = std::move(signs);
  chosen_c_ = std::move(chosen_c);
  log->debug(
      "hoc-svm: {} rooms, {} layer-3 types, descriptor {}-d, {} one-vs-rest "
      "SVMs",
      samples.size(), vocabulary_.layer3().size(), dim, models_.size());
  return Status::Ok();
}

Result<std::vector<double>> HocSvm::Predict(
    const sensor::RoomSession& session) const {
  if (models_.empty())
    return FailedPreconditionError("hoc-svm: Predict before Train");
  RC_ASSIGN_OR_RETURN(std::vector<float> d, DescribeWith(vocabulary_, session));
  if (d.empty()) return Uniform(num_categories_);
  for (std::size_t i = 0; i < d.size(); ++i)
    d[i] = (d[i] - mean_[i]) * inv_std_[i];
  const cv::Mat row(1, static_cast<int>(d.size()), CV_32F, d.data());
  std::vector<double> f(trained_.size());
  RC_RETURN_IF_ERROR(GuardOpenCv("hoc-svm: predict", [&] {
    for (std::size_t k = 0; k < models_.size(); ++k) {
      f[k] = signs_[k] * models_[k]->predict(row, cv::noArray(), kRawFlags) /
             options_.softmax_temperature;
    }
  }));
  const double top = *std::max_element(f.begin(), f.end());
  std::vector<double> p(num_categories_, 0.0);
  for (std::size_t k = 0; k < trained_.size(); ++k)
    p[trained_[k]] = std::exp(f[k] - top);
  return Normalized(std::move(p), trained_);
}

}  // namespace roomcat::baselines
