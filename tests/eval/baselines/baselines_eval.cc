// Accuracy check of the Table 4 baselines (issue 8) on a dataset directory:
// leave-one-room-out (paper §7.1.4) or leave-one-flat-out cross-validation;
// prints the confusion matrix in % (rows: true category), Msr, Acc and Std
// (paper §7.1.5) per baseline. The official Table 4 comes from
// `roomcat eval --experiment baselines`; this is the baselines lane's check.
//
// usage: baselines_eval --dataset DIR [--protocol loo|flat] [--baseline
// NAME]...
//                       [--threads N] [--max-folds K] [--mozos-vote soft|hard]
// --max-folds K runs only K folds spread over the protocol's folds (a quick
// look; the matrix then covers only their test rooms).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/baselines/mozos_adaboost.h"
#include "core/baselines/room_classifier.h"
#include "core/common/categories.h"
#include "core/common/thread_pool.h"
#include "core/sim/dataset.h"

namespace {

using roomcat::CategoryId;
using roomcat::CategorySet;
using roomcat::Status;

int Fail(const Status& s) {
  std::fprintf(stderr, "%s\n", s.ToString().c_str());
  return 1;
}

struct Args {
  std::string dataset;
  std::string protocol = "loo";
  std::vector<std::string> baselines;
  int threads = 2;
  int max_folds = 0;
  std::string mozos_vote = "soft";  // MozosOptions::vote
};

struct Room {
  roomcat::sensor::RoomSession session;
  CategoryId category = 0;
};

void PrintMatrix(const std::string& name,
                 const std::vector<std::vector<int>>& counts,
                 const CategorySet& cats) {
  const int k = cats.size();
  std::printf("\n%s\t", name.c_str());
  for (int c = 0; c < k; ++c) std::printf("%s\t", cats.abbrev(c).c_str());
  std::printf("\n");
  std::vector<double> diag;
  int correct = 0, total = 0;
  for (int t = 0; t < k; ++t) {
    int row = 0;
    for (int p = 0; p < k; ++p) row += counts[t][p];
    total += row;
    correct += counts[t][t];
    std::printf("%s\t", cats.abbrev(t).c_str());
    for (int p = 0; p < k; ++p) {
      std::printf("%.2f\t", row ? 100.0 * counts[t][p] / row : 0.0);
    }
    std::printf("\n");
    if (row) diag.push_back(100.0 * counts[t][t] / row);
  }
  double msr = 0, var = 0;
  for (double d : diag) msr += d;
  msr /= std::max<std::size_t>(1, diag.size());
  for (double d : diag) var += (d - msr) * (d - msr);
  // The paper's Std is the sample standard deviation (n − 1) of the
  // diagonal: Table 4's 34.95 / 25.55 come out only that way.
  const double std_dev =
      std::sqrt(var / std::max<std::size_t>(1, diag.size() - 1));
  std::printf("Msr %.2f  Acc %.2f  Std %.2f  (%d rooms)\n", msr,
              total ? 100.0 * correct / total : 0.0, std_dev, total);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    auto value = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (f == "--dataset")
      a.dataset = value();
    else if (f == "--protocol")
      a.protocol = value();
    else if (f == "--baseline")
      a.baselines.push_back(value());
    else if (f == "--threads")
      a.threads = std::atoi(value().c_str());
    else if (f == "--mozos-vote")
      a.mozos_vote = value();
    else if (f == "--max-folds")
      a.max_folds = std::atoi(value().c_str());
    else {
      std::fprintf(stderr, "unknown flag %s\n", f.c_str());
      return 2;
    }
  }
  if (a.dataset.empty() || (a.protocol != "loo" && a.protocol != "flat")) {
    std::fprintf(stderr,
                 "usage: baselines_eval --dataset DIR [--protocol loo|flat] "
                 "[--baseline NAME]... "
                 "[--threads N] [--max-folds K]\n");
    return 2;
  }
  if (a.baselines.empty()) a.baselines = roomcat::baselines::BaselineNames();

  auto dataset = roomcat::sim::LoadDataset(a.dataset);
  if (!dataset.ok()) return Fail(dataset.status());
  const CategorySet& cats = CategorySet::Default();
  std::vector<Room> rooms;
  for (const auto& dir : dataset->room_dirs) {
    auto room = roomcat::sim::LoadRoom(dir, {.images = false});
    if (!room.ok()) return Fail(room.status());
    auto c = cats.Find(room->metadata.category());
    if (!c.ok()) return Fail(c.status());
    rooms.push_back({std::move(room->session), *c});
  }
  // Folds: one room, or one flat, out.
  std::map<std::string, std::vector<int>> by_key;
  for (std::size_t r = 0; r < rooms.size(); ++r) {
    const std::string key = a.protocol == "loo" ? rooms[r].session.session_id
                                                : rooms[r].session.flat_id;
    by_key[key].push_back(static_cast<int>(r));
  }
  std::vector<std::vector<int>> folds;
  for (auto& [k, v] : by_key) folds.push_back(v);
  if (a.max_folds > 0 && a.max_folds < static_cast<int>(folds.size())) {
    std::vector<std::vector<int>> some;
    for (int i = 0; i < a.max_folds; ++i)
      some.push_back(folds[i * folds.size() / a.max_folds]);
    folds = std::move(some);
  }
  std::printf("dataset %s: %zu rooms, protocol %s, %zu folds\n",
              a.dataset.c_str(), rooms.size(), a.protocol.c_str(),
              folds.size());

  roomcat::ThreadPool pool(
      roomcat::ThreadPoolOptions{.num_threads = a.threads});
  for (const std::string& name : a.baselines) {
    std::vector<std::vector<int>> counts(cats.size(),
                                         std::vector<int>(cats.size(), 0));
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t f = 0; f < folds.size(); ++f) {
      std::vector<bool> held(rooms.size(), false);
      for (int r : folds[f]) held[r] = true;
      std::vector<roomcat::categorize::TrainingRoom> train;
      for (std::size_t r = 0; r < rooms.size(); ++r) {
        if (!held[r]) train.push_back({&rooms[r].session, rooms[r].category});
      }
      roomcat::baselines::MozosOptions mozos;
      mozos.vote = a.mozos_vote;
      auto classifier = name == "mozos-adaboost"
                            ? roomcat::baselines::MakeMozosAdaBoost(mozos)
                            : roomcat::baselines::MakeBaseline(name);
      if (!classifier.ok()) return Fail(classifier.status());
      if (Status s = (*classifier)->Train(train, cats, &pool); !s.ok())
        return Fail(s);
      for (int r : folds[f]) {
        auto p = (*classifier)->Predict(rooms[r].session);
        if (!p.ok()) return Fail(p.status());
        const CategoryId map =
            std::max_element(p->begin(), p->end()) - p->begin();
        ++counts[rooms[r].category][map];
      }
      std::fprintf(stderr, "\r%s: fold %zu/%zu", name.c_str(), f + 1,
                   folds.size());
    }
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    std::fprintf(stderr, "\n");
    PrintMatrix(name, counts, cats);
    std::printf("%s: %.1f s wall for %zu folds\n", name.c_str(), secs,
                folds.size());
  }
  return 0;
}
