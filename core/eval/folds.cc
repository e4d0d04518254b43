#include "core/eval/folds.h"

#include <algorithm>
#include <charconv>
#include <limits>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <string>

#include "core/learning/seeded_random.h"

namespace roomcat::eval {

const char* FoldSchemeName(FoldScheme s) {
  return s == FoldScheme::kLeaveOneRoomOut ? "room" : "flat";
}

Result<FoldScheme> ParseFoldScheme(std::string_view name) {
  if (name == "room") return FoldScheme::kLeaveOneRoomOut;
  if (name == "flat") return FoldScheme::kLeaveOneFlatOut;
  return InvalidArgumentError("unknown fold scheme '" + std::string(name) +
                              "' (room, flat)");
}

std::vector<int> GroupsOf(const std::vector<std::string>& flat_ids,
                          FoldScheme scheme) {
  std::vector<int> groups(flat_ids.size());
  std::map<std::string, int> index;
  for (std::size_t r = 0; r < flat_ids.size(); ++r) {
    if (scheme == FoldScheme::kLeaveOneRoomOut || flat_ids[r].empty()) {
      // A room without a flat is its own group: key it by its index.
      groups[r] = static_cast<int>(index.size());
      index.emplace("\x01room " + std::to_string(r), groups[r]);
      continue;
    }
    auto [it, inserted] =
        index.emplace(flat_ids[r], static_cast<int>(index.size()));
    groups[r] = it->second;
  }
  return groups;
}

std::string FoldPlan::Describe(uint64_t seed) const {
  if (k == 0) return std::string("leave-one-") + FoldSchemeName(scheme) + "-out";
  return std::to_string(k) + " folds by " + FoldSchemeName(scheme) + " (fold seed " +
         std::to_string(seed) + ")";
}

Result<FoldPlan> ParseFoldPlan(std::string_view text) {
  const size_t colon = text.find(':');
  FoldPlan plan;
  auto scheme = ParseFoldScheme(text.substr(0, colon));
  if (!scheme.ok()) {
    return InvalidArgumentError("unknown fold scheme '" + std::string(text) +
                                "' (room, flat, room:K, flat:K)");
  }
  plan.scheme = *scheme;
  if (colon == std::string_view::npos) return plan;
  const std::string count(text.substr(colon + 1));
  int k = 0;
  const auto [end, error] =
      std::from_chars(count.data(), count.data() + count.size(), k);
  if (count.empty() || error != std::errc() ||
      end != count.data() + count.size() || k < 2) {
    return InvalidArgumentError("fold count in '" + std::string(text) +
                                "' must be an integer ≥ 2, got '" + count + "'");
  }
  plan.k = k;
  return plan;
}

Result<std::vector<int>> GroupsOf(const std::vector<std::string>& flat_ids,
                                  const std::vector<int>& labels,
                                  const FoldPlan& plan, uint64_t seed) {
  if (labels.size() != flat_ids.size()) {
    return InvalidArgumentError("fold labels: " + std::to_string(labels.size()) +
                                " for " + std::to_string(flat_ids.size()) + " rooms");
  }
  std::vector<int> unit = GroupsOf(flat_ids, plan.scheme);
  if (plan.k == 0) return unit;
  if (plan.k < 2) {
    return InvalidArgumentError("fold count must be ≥ 2, got " +
                                std::to_string(plan.k));
  }
  int units = 0;
  for (int u : unit) units = std::max(units, u + 1);
  if (plan.k > units) {
    return InvalidArgumentError(
        std::to_string(plan.k) + " folds by " + FoldSchemeName(plan.scheme) +
        " need at least " + std::to_string(plan.k) + " " +
        FoldSchemeName(plan.scheme) + "s, the dataset has " +
        std::to_string(units));
  }
  std::vector<int> order(static_cast<size_t>(units));
  for (int u = 0; u < units; ++u) order[static_cast<size_t>(u)] = u;
  learning::SplitMix64 rng(seed);
  learning::SeededShuffle(order, rng);
  // Stratify: each unit keyed by its rarest category (fewest rooms in the
  // dataset; ties by category), so the rooms of a rare category are dealt
  // to consecutive folds instead of possibly all to one.
  std::map<int, int> rooms_of_category;
  for (int c : labels) ++rooms_of_category[c];
  std::vector<std::pair<int, int>> key(static_cast<size_t>(units),
                                       {std::numeric_limits<int>::max(), 0});
  for (size_t r = 0; r < unit.size(); ++r) {
    const std::pair<int, int> rarity{rooms_of_category[labels[r]], labels[r]};
    key[static_cast<size_t>(unit[r])] = std::min(key[static_cast<size_t>(unit[r])], rarity);
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return key[static_cast<size_t>(a)] < key[static_cast<size_t>(b)];
  });
  std::vector<int> fold_of_unit(static_cast<size_t>(units));
  for (int i = 0; i < units; ++i)
    fold_of_unit[static_cast<size_t>(order[static_cast<size_t>(i)])] = i % plan.k;
  for (int& g : unit) g = fold_of_unit[static_cast<size_t>(g)];
  return unit;
}

namespace {

std::vector<Fold> FoldsOver(const std::vector<int>& rooms,
                            const std::vector<int>& group_of_room) {
  std::set<int> groups;
  for (int r : rooms) groups.insert(group_of_room[r]);
  std::vector<Fold> folds;
  for (int g : groups) {
    Fold f;
    f.group = g;
    for (int r : rooms) (group_of_room[r] == g ? f.test : f.train).push_back(r);
    std::sort(f.train.begin(), f.train.end());
    std::sort(f.test.begin(), f.test.end());
    folds.push_back(std::move(f));
  }
  return folds;
}

}  // namespace

Result<std::vector<Fold>> MakeFolds(const std::vector<int>& group_of_room) {
  std::vector<int> rooms(group_of_room.size());
  for (std::size_t r = 0; r < rooms.size(); ++r) rooms[r] = static_cast<int>(r);
  std::vector<Fold> folds = FoldsOver(rooms, group_of_room);
  if (folds.size() < 2) {
    return InvalidArgumentError(
        "cross-validation needs at least two rooms (or flats), got " +
        std::to_string(folds.size()));
  }
  return folds;
}

std::vector<Fold> InnerFolds(const std::vector<int>& rooms,
                             const std::vector<int>& group_of_room) {
  return FoldsOver(rooms, group_of_room);
}

Result<int64_t> ForEachOuterFold(
    const std::vector<Fold>& folds, const std::vector<int>& group_of_room,
    int max_inner_folds, uint64_t seed, ThreadPool* pool,
    const std::function<Status(size_t, const Fold&, const std::vector<Fold>&)>& body,
    const std::function<void(int, int)>& progress) {
  if (max_inner_folds < 0) {
    return InvalidArgumentError("max_inner_folds must be ≥ 0, got " +
                                std::to_string(max_inner_folds));
  }
  std::vector<Status> status(folds.size());
  std::vector<int64_t> inner_run(folds.size(), 0);
  std::mutex mutex;
  int done = 0;
  ParallelFor(pool, folds.size(), [&](size_t f) {
    const Fold& outer = folds[f];
    std::vector<Fold> inner = InnerFolds(outer.train, group_of_room);
    if (max_inner_folds > 0 && static_cast<int>(inner.size()) > max_inner_folds) {
      std::mt19937_64 rng(seed * 1000003ull + static_cast<uint64_t>(outer.group));
      std::shuffle(inner.begin(), inner.end(), rng);
      inner.resize(max_inner_folds);
    }
    if (Status s = body(f, outer, inner); !s.ok()) {
      status[f] = s.WithContext("outer fold " + std::to_string(f));
      return;
    }
    inner_run[f] = static_cast<int64_t>(inner.size());
    std::lock_guard<std::mutex> lock(mutex);
    if (progress) progress(++done, static_cast<int>(folds.size()));
  });
  for (const Status& s : status) RC_RETURN_IF_ERROR(s);
  int64_t total = 0;
  for (int64_t n : inner_run) total += n;
  return total;
}

}  // namespace roomcat::eval
