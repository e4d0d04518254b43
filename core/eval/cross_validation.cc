#include "core/eval/cross_validation.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>

#include "core/categorize/shape_model.h"
#include "core/learning/category_members.h"

namespace roomcat::eval {
namespace {

constexpr float kNone = -std::numeric_limits<float>::infinity();

}  // namespace

Result<std::vector<Distribution>> LaserTrainPredict(
    const LaserData& data, const std::vector<int>& train_rooms,
    const std::vector<int>& test_rooms, categorize::DictionaryMethod method,
    const categorize::TrainerOptions& options, LaserModelStats* stats) {
  if (data.psi == nullptr) return InvalidArgumentError("laser data without ψ");
  const int k = data.num_categories;
  std::vector<char> is_train(data.room_label.size(), 0);
  for (int r : train_rooms) is_train[r] = 1;
  for (int r : test_rooms) {
    if (is_train[r]) {
      return InvalidArgumentError("room " + std::to_string(r) +
                                  " is in both train and test");
    }
  }
  // Training LMVGs grouped by the categories that have any (MCABE and AP
  // need every category they see to be non-empty).
  std::vector<std::vector<learning::ElementId>> by_category(k);
  for (int g = 0; g < static_cast<int>(data.graph_room.size()); ++g) {
    if (is_train[data.graph_room[g]])
      by_category[data.room_label[data.graph_room[g]]].push_back(g);
  }
  learning::CategoryMembers members;
  std::vector<CategoryId> present;
  for (int c = 0; c < k; ++c) {
    if (!by_category[c].empty()) {
      members.members.push_back(by_category[c]);
      present.push_back(c);
    }
  }
  if (present.empty())
    return FailedPreconditionError("no training LMVG in this fold");
  if (!data.room_group.empty() && data.room_group.size() != data.room_label.size()) {
    return InvalidArgumentError("laser data has " + std::to_string(data.room_group.size()) +
                                " fold groups for " + std::to_string(data.room_label.size()) +
                                " rooms");
  }
  auto group_of = [&](int room) {
    return data.room_group.empty() ? room : data.room_group[room];
  };
  if (!data.shape.empty() && data.shape.size() != data.graph_room.size()) {
    return InvalidArgumentError("laser data has " + std::to_string(data.shape.size()) +
                                " shapes for " + std::to_string(data.graph_room.size()) +
                                " LMVGs");
  }
  std::vector<std::vector<learning::ElementId>> exemplars(k);
  RC_ASSIGN_OR_RETURN(
      learning::CategoryMembers chosen,
      categorize::SelectDictionary(method, *data.psi, members, options,
                                   /*vision=*/false, /*pool=*/nullptr));
  int total = 0;
  for (int i = 0; i < chosen.num_categories(); ++i) {
    exemplars[present[i]] = chosen.members[i];
    total += static_cast<int>(chosen.members[i].size());
  }
  // c_i of the calibrated eq. (8), from training LMVGs only.
  std::vector<double> calibration(k, 1.0);
  if (data.calibrate_per_category) {
    for (int c = 0; c < k; ++c) {
      if (exemplars[c].empty()) continue;
      double sum = 0;
      int64_t count = 0;
      std::vector<double> row(exemplars[c].size());
      for (learning::ElementId g : by_category[c]) {
        RC_RETURN_IF_ERROR(data.psi->Affinities(g, exemplars[c], row));
        for (size_t e = 0; e < row.size(); ++e) {
          if (exemplars[c][e] == g) continue;
          sum += row[e];
          ++count;
        }
      }
      if (count > 0 && sum > 0) calibration[c] = sum / count;
    }
  }
  double temperature = 0;
  if (data.calibrate_temperature) {
    std::vector<learning::ElementId> rows;
    std::vector<CategoryId> labels;
    for (int c = 0; c < k; ++c) {
      rows.insert(rows.end(), by_category[c].begin(), by_category[c].end());
      labels.insert(labels.end(), by_category[c].size(), c);
    }
    RC_ASSIGN_OR_RETURN(
        std::vector<double> t,
        categorize::CalibrateLaserTemperature(
            *data.psi, rows, labels, exemplars,
            [&](learning::ElementId e) { return group_of(data.graph_room[e]); }, {data.vote},
            calibration));
    temperature = t[0];
  }
  // p(shape | c), fitted on the training LMVGs only.
  std::optional<categorize::ShapeModel> shape_model;
  if (!data.shape.empty()) {
    std::vector<lmvg::Shape> shapes;
    std::vector<CategoryId> labels;
    for (int c = 0; c < k; ++c) {
      for (learning::ElementId g : by_category[c]) {
        shapes.push_back(data.shape[g]);
        labels.push_back(c);
      }
    }
    RC_ASSIGN_OR_RETURN(shape_model, categorize::ShapeModel::Fit(shapes, labels, k));
  }
  auto with_shape = [&](int g, Distribution d) -> Result<Distribution> {
    if (!shape_model) return d;
    RC_ASSIGN_OR_RETURN(std::vector<double> ll, shape_model->LogLikelihood(data.shape[g]));
    return categorize::WithShapeLikelihood(d, ll);
  };
  std::vector<std::vector<int>> graphs_of_room(data.room_label.size());
  for (int g = 0; g < static_cast<int>(data.graph_room.size()); ++g)
    graphs_of_room[data.graph_room[g]].push_back(g);
  // The distribution of LMVG g, leaving out the exemplars of fold group
  // `skip_group` (-1: none), so that a training LMVG is not scored against
  // its own copy (or its flat's).
  auto lmvg_distribution = [&](int g, int skip_group) -> Result<Distribution> {
    std::vector<std::vector<double>> psi(k);
    std::vector<learning::ElementId> kept;
    for (int c = 0; c < k; ++c) {
      const std::vector<learning::ElementId>* ids = &exemplars[c];
      if (skip_group >= 0) {
        kept.clear();
        for (learning::ElementId e : exemplars[c])
          if (group_of(data.graph_room[e]) != skip_group) kept.push_back(e);
        ids = &kept;
      }
      psi[c].resize(ids->size());
      RC_RETURN_IF_ERROR(data.psi->Affinities(g, *ids, psi[c]));
    }
    Distribution d;
    if (data.calibrate_temperature) {
      // μ per category (divided by c_i); -inf for one without exemplars.
      Eigen::RowVectorXf mu(k);
      for (int c = 0; c < k; ++c) {
        mu[c] = psi[c].empty() ? kNone
                               : static_cast<float>(
                                     categorize::LaserCategoryScore(psi[c], data.vote) /
                                     calibration[c]);
      }
      d.available = true;
      d.p = vision::TemperatureSoftmax(mu, temperature);
    } else {
      for (int c = 0; c < k; ++c) {
        for (double& v : psi[c]) v /= calibration[c];
      }
      RC_ASSIGN_OR_RETURN(d, categorize::LaserPartDistribution(psi, data.vote));
    }
    return with_shape(g, std::move(d));
  };
  auto room_distribution = [&](int r, int skip_group) -> Result<Distribution> {
    std::vector<Distribution> votes;
    for (int g : graphs_of_room[r]) {
      RC_ASSIGN_OR_RETURN(Distribution d, lmvg_distribution(g, skip_group));
      votes.push_back(std::move(d));
    }
    return categorize::SoftVote(votes, k);
  };
  // w of the recall balance, from the training rooms only.
  std::vector<double> balance;
  if (data.balance_recall) {
    std::vector<Distribution> train;
    std::vector<CategoryId> labels;
    for (int r : train_rooms) {
      // A room whose own category has no exemplar outside its group can
      // never be recalled here, whatever the weights: it says nothing
      // about them, so it is left out (else it would pull its category's
      // weight down).
      const CategoryId c = data.room_label[r];
      const bool recallable =
          std::any_of(exemplars[c].begin(), exemplars[c].end(), [&](learning::ElementId e) {
            return group_of(data.graph_room[e]) != group_of(r);
          });
      if (!recallable) continue;
      RC_ASSIGN_OR_RETURN(Distribution d, room_distribution(r, group_of(r)));
      train.push_back(std::move(d));
      labels.push_back(data.room_label[r]);
    }
    RC_ASSIGN_OR_RETURN(balance, categorize::FitRecallBalance(train, labels, k, data.balance_std_penalty));
  }
  if (stats) {
    stats->training_lmvgs = members.total();
    stats->exemplars = total;
    stats->calibration = calibration;
    stats->temperature = temperature;
    stats->balance = balance;
  }

  std::vector<Distribution> out;
  for (int r : test_rooms) {
    RC_ASSIGN_OR_RETURN(Distribution room, room_distribution(r, -1));
    if (!balance.empty()) {
      RC_ASSIGN_OR_RETURN(room, categorize::ApplyRecallBalance(room, balance));
    }
    out.push_back(std::move(room));
  }
  return out;
}

Result<VisionNeighbours> VisionNeighbours::Compute(
    const VisionData& data, const std::vector<int>& group_of_room,
    ThreadPool* pool, const std::function<void(int, int)>& progress) {
  const int n = static_cast<int>(data.parts.rows());
  const int k = data.num_categories;
  if (static_cast<int>(data.part_room.size()) != n) {
    return InvalidArgumentError("part_room does not match the parts");
  }
  VisionNeighbours nn;
  nn.n_ = n;
  nn.k_ = k;
  nn.value_.assign(static_cast<size_t>(n) * k * 2, kNone);
  nn.group_.assign(static_cast<size_t>(n) * k * 2, -1);
  if (n == 0) return nn;
  std::vector<int> group(n), label(n);
  for (int i = 0; i < n; ++i) {
    group[i] = group_of_room[data.part_room[i]];
    label[i] = data.room_label[data.part_room[i]];
  }
  const Eigen::VectorXf sq = data.parts.rowwise().squaredNorm();
  constexpr int kBlock = 256;
  const int blocks = (n + kBlock - 1) / kBlock;
  std::mutex progress_mu;
  int blocks_done = 0;
  ParallelFor(pool, static_cast<size_t>(blocks), [&](size_t b) {
    const int begin = static_cast<int>(b) * kBlock;
    const int rows = std::min(kBlock, n - begin);
    // Squared distances of this block's parts to all parts.
    Eigen::MatrixXf dot =
        data.parts.middleRows(begin, rows) * data.parts.transpose();
    for (int a = 0; a < rows; ++a) {
      const int i = begin + a;
      float* val = &nn.value_[static_cast<size_t>(i) * k * 2];
      int* grp = &nn.group_[static_cast<size_t>(i) * k * 2];
      for (int j = 0; j < n; ++j) {
        const int gj = group[j];
        if (gj == group[i]) continue;
        const float d2 = std::max(0.0f, sq[i] + sq[j] - 2.0f * dot(a, j));
        const float v = -std::sqrt(d2);
        float* cv = val + 2 * label[j];
        int* cg = grp + 2 * label[j];
        if (v > cv[0]) {
          if (cg[0] != gj) {  // the old best moves down (it is another group)
            cv[1] = cv[0];
            cg[1] = cg[0];
          }
          cv[0] = v;
          cg[0] = gj;
        } else if (v > cv[1] && gj != cg[0]) {
          cv[1] = v;
          cg[1] = gj;
        }
      }
    }
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mu);
      progress(++blocks_done, blocks);
    }
  });
  return nn;
}

float VisionNeighbours::Best(int part, CategoryId c, int excluded_group) const {
  const size_t o = (static_cast<size_t>(part) * k_ + c) * 2;
  if (group_[o] >= 0 && group_[o] != excluded_group) return value_[o];
  if (group_[o + 1] >= 0 && group_[o + 1] != excluded_group)
    return value_[o + 1];
  return kNone;
}

Result<double> VisionTemperature(
    const VisionData& data, const VisionNeighbours& nn,
    const std::vector<int>& group_of_room, int excluded_group,
    const vision::TemperatureCalibrationOptions& options) {
  const int k = data.num_categories;
  std::vector<int> rows;
  for (int i = 0; i < nn.num_parts(); ++i) {
    if (group_of_room[data.part_room[i]] != excluded_group) rows.push_back(i);
  }
  if (rows.empty())
    return FailedPreconditionError("no training part to calibrate τ on");
  Eigen::MatrixXf best(static_cast<int>(rows.size()), k);
  std::vector<CategoryId> labels(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    labels[r] = data.room_label[data.part_room[rows[r]]];
    for (int c = 0; c < k; ++c)
      best(static_cast<int>(r), c) = nn.Best(rows[r], c, excluded_group);
  }
  RC_ASSIGN_OR_RETURN(vision::TemperatureCalibration cal,
                      vision::CalibrateTemperature(best, labels, options));
  return cal.temperature;
}

namespace {

// The vision distribution of `room`: per image, the soft vote of its parts
// (CategorizeImage), each part's category affinities given by best(part, c);
// per room, the vote of its images (VoteRoom). Unavailable without a part.
template <typename Best>
Result<Distribution> VoteRoomParts(const VisionData& data, int room,
                                   double temperature, const Best& best) {
  const int k = data.num_categories;
  std::vector<std::vector<double>> images;
  std::vector<double> sum(k, 0.0);
  int current = -1, parts_in_image = 0;
  auto close_image = [&] {
    if (parts_in_image == 0) return;
    double total = 0;
    for (double v : sum) total += v;
    for (double& v : sum) v /= total;
    images.push_back(sum);
    sum.assign(k, 0.0);
    parts_in_image = 0;
  };
  Eigen::RowVectorXf row(k);
  for (int i = 0; i < static_cast<int>(data.part_room.size()); ++i) {
    if (data.part_room[i] != room) continue;
    if (data.part_image[i] != current) {
      close_image();
      current = data.part_image[i];
    }
    for (int c = 0; c < k; ++c) row[c] = best(i, c);
    const std::vector<double> p = vision::TemperatureSoftmax(row, temperature);
    for (int c = 0; c < k; ++c) sum[c] += p[c];
    ++parts_in_image;
  }
  close_image();
  if (images.empty()) return Distribution::Unavailable(k);
  RC_ASSIGN_OR_RETURN(std::vector<double> p, vision::VoteRoom(images));
  return Distribution{std::move(p), true};
}

// Entry (i, c): the largest affinity of part i to an exemplar of category c
// (`exemplars`, part ids per category) whose group is not part i's own;
// -inf when there is none.
Eigen::MatrixXf BestOutsideOwnGroup(
    const VisionData& data, const std::vector<int>& group_of_room,
    const std::vector<std::vector<learning::ElementId>>& exemplars,
    ThreadPool* pool) {
  const int n = static_cast<int>(data.parts.rows());
  const int k = data.num_categories;
  std::vector<int> ids, label, group;
  for (int c = 0; c < static_cast<int>(exemplars.size()); ++c) {
    for (learning::ElementId e : exemplars[c]) {
      ids.push_back(static_cast<int>(e));
      label.push_back(c);
      group.push_back(group_of_room[data.part_room[e]]);
    }
  }
  const int m = static_cast<int>(ids.size());
  vision::FeatureMatrix ex(m, data.parts.cols());
  for (int j = 0; j < m; ++j) ex.row(j) = data.parts.row(ids[j]);
  const Eigen::VectorXf ex_sq = ex.rowwise().squaredNorm();
  Eigen::MatrixXf best = Eigen::MatrixXf::Constant(n, k, kNone);
  constexpr int kBlock = 256;
  const int blocks = (n + kBlock - 1) / kBlock;
  ParallelFor(pool, static_cast<size_t>(blocks), [&](size_t b) {
    const int begin = static_cast<int>(b) * kBlock;
    const int rows = std::min(kBlock, n - begin);
    const Eigen::MatrixXf dot = data.parts.middleRows(begin, rows) * ex.transpose();
    for (int a = 0; a < rows; ++a) {
      const int i = begin + a;
      const int own = group_of_room[data.part_room[i]];
      const float sq = data.parts.row(i).squaredNorm();
      for (int j = 0; j < m; ++j) {
        if (group[j] == own) continue;
        const float v = -std::sqrt(std::max(0.0f, sq + ex_sq[j] - 2.0f * dot(a, j)));
        float& cell = best(i, label[j]);
        if (v > cell) cell = v;
      }
    }
  });
  return best;
}

}  // namespace

Result<Distribution> VisionPredict(const VisionData& data,
                                   const VisionNeighbours& nn, int room,
                                   int excluded_group, double temperature) {
  return VoteRoomParts(data, room, temperature, [&](int i, int c) {
    return nn.Best(i, static_cast<CategoryId>(c), excluded_group);
  });
}

Result<CvRun> LaserCrossValidate(
    const LaserData& data, const std::vector<Fold>& folds,
    categorize::DictionaryMethod method,
    const categorize::TrainerOptions& options, ThreadPool* pool,
    const std::function<void(int, int)>& progress) {
  CvRun run;
  run.folds = static_cast<int>(folds.size());
  run.rooms.assign(data.room_label.size(),
                   Distribution::Unavailable(data.num_categories));
  std::vector<Status> status(folds.size());
  std::vector<int64_t> exemplars(folds.size(), 0);
  std::mutex mutex;
  int done = 0;
  // Folds in parallel; each fold's selection runs on its thread alone.
  ParallelFor(pool, folds.size(), [&](size_t f) {
    LaserModelStats stats;
    auto d = LaserTrainPredict(data, folds[f].train, folds[f].test, method,
                               options, &stats);
    if (!d.ok()) {
      status[f] = d.status().WithContext("fold " + std::to_string(f));
      return;
    }
    for (size_t t = 0; t < folds[f].test.size(); ++t)
      run.rooms[folds[f].test[t]] = (*d)[t];
    exemplars[f] = stats.exemplars;
    std::lock_guard<std::mutex> lock(mutex);
    if (progress) progress(++done, static_cast<int>(folds.size()));
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);
  for (int64_t e : exemplars) run.exemplars_total += e;
  return run;
}

Result<CvRun> VisionCrossValidate(const VisionData& data,
                                  const VisionNeighbours& nn,
                                  const std::vector<int>& group_of_room,
                                  const std::vector<Fold>& folds,
                                  ThreadPool* pool) {
  CvRun run;
  run.folds = static_cast<int>(folds.size());
  run.rooms.assign(data.room_label.size(),
                   Distribution::Unavailable(data.num_categories));
  run.temperature.assign(folds.size(), 0.0);
  std::vector<Status> status(folds.size());
  ParallelFor(pool, folds.size(), [&](size_t f) {
    auto tau = VisionTemperature(data, nn, group_of_room, folds[f].group);
    if (!tau.ok()) {
      status[f] = tau.status().WithContext("fold " + std::to_string(f));
      return;
    }
    run.temperature[f] = *tau;
    for (int r : folds[f].test) {
      // The room's own group is the held-out one: excluded by construction.
      auto d = VisionPredict(data, nn, r, -1, *tau);
      if (!d.ok()) {
        status[f] = d.status();
        return;
      }
      run.rooms[r] = *d;
    }
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);
  return run;
}

Result<CvRun> VisionDictionaryCrossValidate(
    const VisionData& data, const std::vector<int>& group_of_room,
    const std::vector<Fold>& folds, categorize::DictionaryMethod method,
    const categorize::TrainerOptions& options, ThreadPool* pool,
    const std::function<void(int, int)>& progress) {
  const int n = static_cast<int>(data.parts.rows());
  const int k = data.num_categories;
  if (static_cast<int>(data.part_room.size()) != n ||
      static_cast<int>(data.part_image.size()) != n) {
    return InvalidArgumentError("part_room / part_image do not match the parts");
  }
  std::vector<std::vector<float>> vectors(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    vectors[i].assign(data.parts.row(i).data(),
                      data.parts.row(i).data() + data.parts.cols());
  }
  RC_ASSIGN_OR_RETURN(auto psi, learning::VectorAffinityProvider::Create(vectors));
  vectors.clear();
  CvRun run;
  run.folds = static_cast<int>(folds.size());
  run.rooms.assign(data.room_label.size(), Distribution::Unavailable(k));
  run.temperature.assign(folds.size(), 0.0);
  run.exemplars_per_category.assign(static_cast<size_t>(k), 0);
  for (size_t f = 0; f < folds.size(); ++f) {
    const std::string where = "fold " + std::to_string(f);
    std::vector<char> in_train(data.room_label.size(), 0);
    for (int r : folds[f].train) in_train[r] = 1;
    learning::CategoryMembers members;
    members.members.resize(static_cast<size_t>(k));
    for (int i = 0; i < n; ++i) {
      if (in_train[data.part_room[i]])
        members.members[data.room_label[data.part_room[i]]].push_back(i);
    }
    for (int c = 0; c < k; ++c) {
      if (members.members[c].empty()) {
        return FailedPreconditionError(where + ": category " + std::to_string(c) +
                                       " has no training part");
      }
    }
    auto exemplars = categorize::SelectDictionary(method, *psi, members, options,
                                                  /*vision=*/true, pool);
    if (!exemplars.ok()) return exemplars.status().WithContext(where);
    run.exemplars_total += exemplars->total();
    for (int c = 0; c < k; ++c) run.exemplars_per_category[c] += exemplars->members[c].size();
    const Eigen::MatrixXf best =
        BestOutsideOwnGroup(data, group_of_room, exemplars->members, pool);
    std::vector<int> rows;
    for (int i = 0; i < n; ++i)
      if (in_train[data.part_room[i]]) rows.push_back(i);
    Eigen::MatrixXf train_best(static_cast<int>(rows.size()), k);
    std::vector<CategoryId> labels(rows.size());
    for (size_t r = 0; r < rows.size(); ++r) {
      train_best.row(static_cast<int>(r)) = best.row(rows[r]);
      labels[r] = data.room_label[data.part_room[rows[r]]];
    }
    auto cal = vision::CalibrateTemperature(train_best, labels);
    if (!cal.ok()) return cal.status().WithContext(where);
    run.temperature[f] = cal->temperature;
    for (int r : folds[f].test) {
      auto d = VoteRoomParts(data, r, cal->temperature,
                             [&](int i, int c) { return best(i, c); });
      if (!d.ok()) return d.status().WithContext(where);
      run.rooms[r] = std::move(*d);
    }
    if (progress) progress(static_cast<int>(f) + 1, static_cast<int>(folds.size()));
  }
  return run;
}

}  // namespace roomcat::eval
