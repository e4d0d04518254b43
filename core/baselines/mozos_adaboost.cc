#include "core/baselines/mozos_adaboost.h"

#include <algorithm>
#include <cmath>

#include "core/baselines/ml_util.h"
#include "core/baselines/training_set.h"
#include "core/common/logging.h"
#include "core/common/options.h"
#include "core/laser/scan_view.h"

namespace roomcat::baselines {
namespace {

Result<int> BoostType(const std::string& name) {
  if (name == "discrete") return static_cast<int>(cv::ml::Boost::DISCRETE);
  if (name == "real") return static_cast<int>(cv::ml::Boost::REAL);
  if (name == "logit") return static_cast<int>(cv::ml::Boost::LOGIT);
  if (name == "gentle") return static_cast<int>(cv::ml::Boost::GENTLE);
  return InvalidArgumentError(
      "mozos.boost_type must be discrete, real, logit or gentle, got '" + name +
      "'");
}

constexpr int kRawFlags = static_cast<int>(cv::ml::StatModel::RAW_OUTPUT) |
                          static_cast<int>(cv::ml::DTrees::PREDICT_SUM);

}  // namespace

Status MozosOptions::Validate() const {
  RC_RETURN_IF_ERROR(features.Validate());
  if (train_scan_stride < 1 || predict_scan_stride < 1) {
    return InvalidArgumentError(
        "mozos.train_scan_stride and predict_scan_stride must be >= 1");
  }
  if (max_train_scans_per_room < 0) {
    return InvalidArgumentError(
        "mozos.max_train_scans_per_room must be >= 0 (0 = all)");
  }
  RC_RETURN_IF_ERROR(BoostType(boost_type).status());
  if (weak_count < 1)
    return InvalidArgumentError("mozos.weak_count must be >= 1");
  if (max_depth < 1)
    return InvalidArgumentError("mozos.max_depth must be >= 1");
  RC_RETURN_IF_ERROR(
      CheckRange("mozos.weight_trim_rate", weight_trim_rate, 0, 1));
  RC_RETURN_IF_ERROR(CheckPositive("mozos.score_scale", score_scale));
  if (vote != "soft" && vote != "hard") {
    return InvalidArgumentError("mozos.vote must be soft or hard, got '" +
                                vote + "'");
  }
  return Status::Ok();
}

Result<std::unique_ptr<RoomClassifier>> MakeMozosAdaBoost(
    const MozosOptions& options) {
  RC_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<RoomClassifier>(
      std::make_unique<MozosAdaBoost>(options));
}

Status MozosAdaBoost::Train(const std::vector<categorize::TrainingRoom>& rooms,
                            const CategorySet& categories, ThreadPool* pool) {
  untrimmed_retries_ = 0;
  RC_RETURN_IF_ERROR(
      ValidateTrainingRooms(rooms, categories, "mozos-adaboost"));
  // Features of the sampled scans, rooms in parallel.
  std::vector<std::vector<std::vector<float>>> per_room(rooms.size());
  std::vector<Status> status(rooms.size());
  ParallelFor(pool, rooms.size(), [&](std::size_t r) {
    const auto& scans = rooms[r].session->scans;
    for (int i :
         PickScans(static_cast<int>(scans.size()), options_.train_scan_stride,
                   options_.max_train_scans_per_room)) {
      auto f = ExtractScanFeatures(laser::ViewOf(scans[i]), options_.features);
      if (!f.ok()) {
        status[r] = f.status().WithContext("mozos-adaboost: room '" +
                                           rooms[r].session->session_id +
                                           "' scan " + std::to_string(i));
        return;
      }
      if (!f->empty()) per_room[r].push_back(std::move(*f));
    }
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);

  std::vector<std::vector<float>> samples;
  std::vector<CategoryId> labels;
  std::vector<float> base_weights;
  int skipped_rooms = 0;
  for (std::size_t r = 0; r < rooms.size(); ++r) {
    if (per_room[r].empty()) {
      ++skipped_rooms;
      continue;
    }
    const float w =
        options_.weight_rooms_equally ? 1.0f / per_room[r].size() : 1.0f;
    for (auto& f : per_room[r]) {
      samples.push_back(std::move(f));
      labels.push_back(rooms[r].category);
      base_weights.push_back(w);
    }
  }
  if (skipped_rooms > 0) {
    Logger("core")->warn(
        "mozos-adaboost: {} training rooms have no usable scan and are skipped",
        skipped_rooms);
  }
  RC_ASSIGN_OR_RETURN(
      std::vector<CategoryId> trained,
      TrainableCategories(labels, categories, "mozos-adaboost"));
  RC_ASSIGN_OR_RETURN(const int boost_type, BoostType(options_.boost_type));

  const cv::Mat x = ToMat(samples);
  // Samples for the sign check: a spread of at most 200.
  cv::Mat probe;
  for (int i = 0; i < x.rows; i += std::max(1, x.rows / 200))
    probe.push_back(x.row(i));
  std::vector<cv::Ptr<cv::ml::Boost>> models(trained.size());
  std::vector<double> signs(trained.size(), 1.0);
  std::vector<Status> train_status(trained.size());
  std::vector<char> retried(trained.size(), 0);
  ParallelFor(pool, trained.size(), [&](std::size_t k) {
    const CategoryId c = trained[k];
    cv::Mat y(x.rows, 1, CV_32S);
    for (int i = 0; i < x.rows; ++i) y.at<int>(i) = labels[i] == c ? 1 : 0;
    const std::vector<float> w =
        OneVsRestWeights(base_weights, labels, c, options_.balance_classes);
    auto train = [&](double trim_rate) {
      return GuardOpenCv(
          "mozos-adaboost: training '" + categories.name(c) + "'", [&] {
            auto data = cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y,
                                                  cv::noArray(), cv::noArray(),
                                                  cv::Mat(w, true));
            auto boost = cv::ml::Boost::create();
            boost->setBoostType(boost_type);
            boost->setWeakCount(options_.weak_count);
            boost->setMaxDepth(options_.max_depth);
            boost->setWeightTrimRate(trim_rate);
            boost->setUseSurrogates(false);
            boost->setCVFolds(0);
            if (!boost->train(data))
              throw cv::Exception(0, "train returned false", "", "", 0);
            signs[k] = RawOutputSign(*boost, probe, kRawFlags);
            models[k] = boost;
          });
    };
    train_status[k] = train(options_.weight_trim_rate);
    // On small, easily separated problems (seen with 12 rooms, one training
    // room of a category), OpenCV's weight trimming can leave a tree node
    // with no weight and OpenCV asserts (fabs(sumw) > 0 in calcValue). A
    // problem that fails with trimming, for that or any reason, is trained
    // again without it; if that fails too, both errors are returned.
    if (!train_status[k].ok() && options_.weight_trim_rate > 0) {
      Logger("core")->warn(
          "mozos-adaboost: '{}' failed with weight trimming {} ({}); "
          "trained again without trimming",
          categories.name(c), options_.weight_trim_rate,
          train_status[k].message());
      const Status first = train_status[k];
      train_status[k] = train(0.0);
      retried[k] = 1;
      if (!train_status[k].ok()) {
        train_status[k] = train_status[k].WithContext(
            "without weight trimming, after failing with it (" + first.message() + ")");
      }
    }
  });
  for (const Status& s : train_status) RC_RETURN_IF_ERROR(s);
  untrimmed_retries_ = static_cast<int>(std::count(retried.begin(), retried.end(), 1));

  num_categories_ = categories.size();
  trained_ = std::move(trained);
  models_ = std::move(models);
  signs_ = std::move(signs);
  Logger("core")->debug(
      "mozos-adaboost: {} scans of {} rooms, {} one-vs-rest models",
      samples.size(), rooms.size() - skipped_rooms, models_.size());
  return Status::Ok();
}

std::vector<std::vector<double>> MozosAdaBoost::ScanDistributions(
    const cv::Mat& features) const {
  std::vector<std::vector<double>> p(features.rows,
                                     std::vector<double>(num_categories_, 0.0));
  cv::Mat raw;
  for (std::size_t k = 0; k < models_.size(); ++k) {
    models_[k]->predict(features, raw, kRawFlags);
    for (int i = 0; i < features.rows; ++i) {
      const double score = signs_[k] * raw.at<float>(i);
      p[i][trained_[k]] = Sigmoid(options_.score_scale * score);
    }
  }
  for (auto& row : p) row = Normalized(std::move(row), trained_);
  return p;
}

Result<std::vector<double>> MozosAdaBoost::PredictScan(
    const sensor::LaserScan& scan) const {
  if (models_.empty()) {
    return FailedPreconditionError("mozos-adaboost: Predict before Train");
  }
  RC_ASSIGN_OR_RETURN(
      auto f, ExtractScanFeatures(laser::ViewOf(scan), options_.features));
  if (f.empty()) return std::vector<double>{};
  std::vector<std::vector<double>> p;
  RC_RETURN_IF_ERROR(GuardOpenCv("mozos-adaboost: predict",
                                 [&] { p = ScanDistributions(ToMat({f})); }));
  return p[0];
}

Result<std::vector<double>> MozosAdaBoost::Predict(
    const sensor::RoomSession& session) const {
  if (models_.empty()) {
    return FailedPreconditionError("mozos-adaboost: Predict before Train");
  }
  std::vector<std::vector<float>> rows;
  for (int i : PickScans(static_cast<int>(session.scans.size()),
                         options_.predict_scan_stride, 0)) {
    auto f =
        ExtractScanFeatures(laser::ViewOf(session.scans[i]), options_.features);
    if (!f.ok()) return f.status().WithContext("scan " + std::to_string(i));
    if (!f->empty()) rows.push_back(std::move(*f));
  }
  if (rows.empty()) return Uniform(num_categories_);
  std::vector<std::vector<double>> per_scan;
  RC_RETURN_IF_ERROR(GuardOpenCv("mozos-adaboost: predict", [&] {
    per_scan = ScanDistributions(ToMat(rows));
  }));
  std::vector<double> votes(num_categories_, 0.0);
  for (const auto& p : per_scan) {
    if (options_.vote == "hard") {
      votes[std::max_element(p.begin(), p.end()) - p.begin()] += 1.0;
    } else {
      for (int c = 0; c < num_categories_; ++c) votes[c] += p[c];
    }
  }
  return Normalized(std::move(votes), trained_);
}

}  // namespace roomcat::baselines
