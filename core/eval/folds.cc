#include "core/eval/folds.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <string>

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
