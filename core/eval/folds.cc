#include "core/eval/folds.h"

#include <algorithm>
#include <map>
#include <set>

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

}  // namespace roomcat::eval
