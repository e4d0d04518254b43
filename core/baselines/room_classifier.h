#ifndef ROOMCAT_CORE_BASELINES_ROOM_CLASSIFIER_H_
#define ROOMCAT_CORE_BASELINES_ROOM_CLASSIFIER_H_

// The laser-only baselines of paper §7.1.7 / Table 4 (SPEC §11) behind one
// interface, so the evaluation harness runs them on the same folds as the
// LMVG + MCABE method:
//   "mozos-adaboost"  single-scan geometric features (Mozos et al. 2005),
//                     one-vs-rest AdaBoost, soft majority vote per room
//                     (core/baselines/mozos_adaboost.h)
//   "hoc-svm"         histograms of layer-3 compositions on a spatial grid
//                     (Uršič et al. 2013), mean + std per room, linear SVM
//                     (core/baselines/hoc_svm.h)
// Everything a classifier learns (including the HoC part vocabulary) is
// learned inside Train from the training rooms only.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/categorize/trainer.h"
#include "core/common/categories.h"
#include "core/common/status.h"
#include "core/common/thread_pool.h"
#include "core/sensor/sensor_types.h"

namespace roomcat::baselines {

class RoomClassifier {
 public:
  virtual ~RoomClassifier() = default;

  // The registry name ("mozos-adaboost", "hoc-svm").
  virtual std::string Name() const = 0;

  // Learns from labelled rooms (replacing what was learned before).
  // INVALID_ARGUMENT when there are no rooms, a null session, a category id
  // outside `categories`, or fewer than two categories among the rooms;
  // FAILED_PRECONDITION when fewer than two categories keep a usable room
  // (e.g. every scan of a category is all no-return). `pool` may be null.
  virtual Status Train(const std::vector<categorize::TrainingRoom>& rooms,
                       const CategorySet& categories, ThreadPool* pool) = 0;

  // A distribution over the training CategorySet (one entry per category,
  // sums to 1; categories absent from training get 0). A room without one
  // usable scan gets the uniform distribution: it carries no evidence.
  // FAILED_PRECONDITION before Train. Deterministic; thread-safe.
  virtual Result<std::vector<double>> Predict(
      const sensor::RoomSession& session) const = 0;
};

// The names MakeBaseline knows, in Table 4 order.
std::vector<std::string> BaselineNames();

// A baseline with default options; INVALID_ARGUMENT for an unknown name
// (the message lists the known ones).
Result<std::unique_ptr<RoomClassifier>> MakeBaseline(std::string_view name);

}  // namespace roomcat::baselines

#endif  // ROOMCAT_CORE_BASELINES_ROOM_CLASSIFIER_H_
