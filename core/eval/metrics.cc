#include "core/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace roomcat::eval {

ConfusionMatrix::ConfusionMatrix(int num_categories)
    : k_(num_categories),
      counts_(static_cast<size_t>(num_categories) * num_categories, 0),
      no_answer_(num_categories, 0) {}

Status ConfusionMatrix::Add(CategoryId truth, CategoryId predicted) {
  if (truth < 0 || truth >= k_) {
    return InvalidArgumentError("true category " + std::to_string(truth) +
                                " outside [0, " + std::to_string(k_) + ")");
  }
  if (predicted < -1 || predicted >= k_) {
    return InvalidArgumentError("predicted category " +
                                std::to_string(predicted) + " outside [-1, " +
                                std::to_string(k_) + ")");
  }
  if (predicted < 0) {
    ++no_answer_[truth];
  } else {
    ++counts_[static_cast<size_t>(truth) * k_ + predicted];
  }
  return Status::Ok();
}

int ConfusionMatrix::count(CategoryId truth, CategoryId predicted) const {
  return counts_[static_cast<size_t>(truth) * k_ + predicted];
}

int ConfusionMatrix::row_total(CategoryId truth) const {
  int n = no_answer_[truth];
  for (int p = 0; p < k_; ++p) n += count(truth, p);
  return n;
}

int ConfusionMatrix::total() const {
  int n = 0;
  for (int t = 0; t < k_; ++t) n += row_total(t);
  return n;
}

int ConfusionMatrix::correct() const {
  int n = 0;
  for (int t = 0; t < k_; ++t) n += count(t, t);
  return n;
}

bool ConfusionMatrix::has_no_answers() const {
  for (int n : no_answer_) {
    if (n > 0) return true;
  }
  return false;
}

double ConfusionMatrix::Percent(CategoryId truth, CategoryId predicted) const {
  const int n = row_total(truth);
  return n == 0 ? 0.0 : 100.0 * count(truth, predicted) / n;
}

double ConfusionMatrix::NoAnswerPercent(CategoryId truth) const {
  const int n = row_total(truth);
  return n == 0 ? 0.0 : 100.0 * no_answer_[truth] / n;
}

Result<Measures> MeasuresFromDiagonal(const std::vector<double>& diagonal) {
  if (diagonal.empty())
    return InvalidArgumentError("no diagonal entries to measure");
  Measures m;
  m.rows = static_cast<int>(diagonal.size());
  for (double d : diagonal) m.msr += d;
  m.msr /= m.rows;
  if (m.rows > 1) {
    double var = 0;
    for (double d : diagonal) var += (d - m.msr) * (d - m.msr);
    m.std = std::sqrt(var / (m.rows - 1));
  }
  return m;
}

Result<Measures> ComputeMeasures(const ConfusionMatrix& m) {
  if (m.total() == 0)
    return InvalidArgumentError("confusion matrix holds no test sample");
  std::vector<double> diagonal;
  for (int t = 0; t < m.num_categories(); ++t) {
    if (m.row_total(t) > 0) diagonal.push_back(m.Percent(t, t));
  }
  RC_ASSIGN_OR_RETURN(Measures out, MeasuresFromDiagonal(diagonal));
  out.acc = 100.0 * m.correct() / m.total();
  return out;
}

Result<MeasuresInterval> BootstrapMeasures(const ConfusionMatrix& m, int resamples,
                                           uint64_t seed, double level) {
  if (resamples < 1) {
    return InvalidArgumentError("bootstrap needs ≥ 1 resample, got " + std::to_string(resamples));
  }
  if (!(level > 0 && level < 1)) {
    return InvalidArgumentError("bootstrap level must lie in (0, 1), got " + std::to_string(level));
  }
  if (m.total() == 0) return InvalidArgumentError("bootstrap of a confusion matrix with no sample");
  const int k = m.num_categories();
  // Each row's outcomes, one entry per test room: the predicted category, or
  // -1 for no answer.
  std::vector<std::vector<CategoryId>> outcomes(k);
  for (int t = 0; t < k; ++t) {
    for (int p = 0; p < k; ++p) outcomes[t].insert(outcomes[t].end(), m.count(t, p), p);
    outcomes[t].insert(outcomes[t].end(), m.no_answer(t), -1);
  }
  std::mt19937_64 rng(seed);
  std::vector<double> msr, acc, sd;
  for (int b = 0; b < resamples; ++b) {
    ConfusionMatrix r(k);
    for (int t = 0; t < k; ++t) {
      const auto& row = outcomes[t];
      if (row.empty()) continue;
      std::uniform_int_distribution<size_t> pick(0, row.size() - 1);
      for (size_t i = 0; i < row.size(); ++i) RC_RETURN_IF_ERROR(r.Add(t, row[pick(rng)]));
    }
    RC_ASSIGN_OR_RETURN(Measures x, ComputeMeasures(r));
    msr.push_back(x.msr);
    acc.push_back(x.acc);
    sd.push_back(x.std);
  }
  // The quantile q of the sorted resamples (nearest rank).
  auto quantile = [&](std::vector<double>& v, double q) {
    std::sort(v.begin(), v.end());
    const double pos = q * static_cast<double>(v.size() - 1);
    return v[static_cast<size_t>(std::lround(pos))];
  };
  MeasuresInterval out;
  out.level = level;
  out.resamples = resamples;
  const double lo = (1 - level) / 2, hi = (1 + level) / 2;
  out.lo.msr = quantile(msr, lo);
  out.hi.msr = quantile(msr, hi);
  out.lo.acc = quantile(acc, lo);
  out.hi.acc = quantile(acc, hi);
  out.lo.std = quantile(sd, lo);
  out.hi.std = quantile(sd, hi);
  RC_ASSIGN_OR_RETURN(Measures point, ComputeMeasures(m));
  out.lo.rows = out.hi.rows = point.rows;
  return out;
}

}  // namespace roomcat::eval
