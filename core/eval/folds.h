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

// A fold scheme as written on a command line: "room" or "flat" (one fold per
// unit), or either with ":K" — K folds, each a set of whole units: the units
// are shuffled with a seed, ordered (stably) by the rarest category among
// their rooms, and dealt round-robin, so every fold gets ⌊units/K⌋ or
// ⌈units/K⌉ of them and a category's rooms spread over the folds (exactly
// stratified for rooms; as far as whole flats allow for flats). K folds make
// per-fold learning that is too slow for one fold per room (vision AP /
// MCABE, the baselines on `large`) affordable, at the price of training on
// (K−1)/K of the data.
struct FoldPlan {
  FoldScheme scheme = FoldScheme::kLeaveOneRoomOut;
  int k = 0;  // 0: one fold per unit; else ≥ 2
  // "leave-one-room-out", "10 folds by flat (fold seed 3)".
  std::string Describe(uint64_t seed) const;
};
Result<FoldPlan> ParseFoldPlan(std::string_view text);

// Each room's fold under `plan`: GroupsOf(flat_ids, plan.scheme) when k = 0,
// else the units of that scheme dealt to k folds as FoldPlan says, with
// `labels` (one category per room) for the stratification. INVALID_ARGUMENT
// when k exceeds the number of units (a fold would be empty) or the labels
// do not match the rooms.
Result<std::vector<int>> GroupsOf(const std::vector<std::string>& flat_ids,
                                  const std::vector<int>& labels,
                                  const FoldPlan& plan, uint64_t seed);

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
