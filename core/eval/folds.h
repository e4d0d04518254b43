#ifndef ROOMCAT_CORE_EVAL_FOLDS_H_
#define ROOMCAT_CORE_EVAL_FOLDS_H_

// Cross-validation folds over a dataset's rooms (SPEC §11): leave-one-room-out
// (the paper's protocol, §7.1.4) and leave-one-flat-out (rooms of one flat
// share walls, door styles and the simulation's plan scale, so the stricter
// figure holds a whole flat out).

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"
#include "core/common/thread_pool.h"

namespace roomcat::eval {

enum class FoldScheme { kLeaveOneRoomOut, kLeaveOneFlatOut };
const char* FoldSchemeName(FoldScheme s);                   // "room" | "flat"
Result<FoldScheme> ParseFoldScheme(std::string_view name);  // "room" | "flat"

// The held-out unit of every room: its own index (room scheme) or its flat's
// index among the distinct flat ids in first-seen order (flat scheme). Rooms
// with an empty flat id are their own flat.
std::vector<int> GroupsOf(const std::vector<std::string>& flat_ids,
                          FoldScheme scheme);

struct Fold {
  int group = 0;           // the held-out group
  std::vector<int> train;  // room indices, ascending
  std::vector<int> test;   // room indices, ascending; disjoint from train
};

// One fold per group, in group order. INVALID_ARGUMENT when there are fewer
// than two groups (nothing would be left to train on).
Result<std::vector<Fold>> MakeFolds(const std::vector<int>& group_of_room);

// The folds of `rooms` only (a training set), holding out one group at a
// time among the groups present: the inner cross-validation of SPEC §10.
std::vector<Fold> InnerFolds(const std::vector<int>& rooms,
                             const std::vector<int>& group_of_room);

// The nested cross-validation scaffold shared by every inner-CV choice (the
// fusion weight, the laser variant): outer folds in parallel on `pool`, each
// handed its inner folds — at most `max_inner_folds` of them (0 = all), a
// subset drawn with a seed of (`seed`, the outer group) — and its index.
// The first error wins, named by its outer fold; `progress(done, total)` is
// called (serialised) after each outer fold. Returns the inner folds run.
Result<int64_t> ForEachOuterFold(
    const std::vector<Fold>& folds, const std::vector<int>& group_of_room,
    int max_inner_folds, uint64_t seed, ThreadPool* pool,
    const std::function<Status(size_t, const Fold&, const std::vector<Fold>&)>& body,
    const std::function<void(int, int)>& progress = nullptr);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_FOLDS_H_
