#ifndef ROOMCAT_CORE_LEARNING_MINIBATCH_H_
#define ROOMCAT_CORE_LEARNING_MINIBATCH_H_

// The sequential mini-batch wrapper around MCABE-core (paper §5.2, Fig. 8;
// SPEC §9). Offline: the elements of each category are split evenly into n1
// batches (batch i takes the i-th share of every category), MCABE-core runs
// per batch, the exemplars are stacked per category and re-batched, until an
// epoch is a single batch. Online: a new batch goes through MCABE-core, its
// exemplars are stacked onto the current dictionary, and another epoch runs
// whenever the dictionary exceeds its size limit.
//
// Memory is bounded by the batch size: each batch gets its own affinity cache
// (SubsetCachingAffinityProvider, a dense table over the batch's ids) over the
// caller's source, freed when the batch is done, so at most one batch's pairs
// are held. The source should therefore be
// uncached (a DenseAffinityProvider, a VectorAffinityProvider, or a
// FunctionAffinityProvider with cache = false); a caching source holds what
// it holds.

#include <cstdint>
#include <vector>

#include "core/common/status.h"
#include "core/learning/affinity_provider.h"
#include "core/learning/category_members.h"
#include "core/learning/mcabe.h"

namespace roomcat {
class ThreadPool;
}

namespace roomcat::learning {

struct MiniBatchOptions {
  // Most elements in one batch (all categories together); the number of
  // batches of an epoch is the smallest that keeps every batch within it.
  // Must be >= the number of categories.
  int batch_size = 2000;
  // n1 of Fig. 8a: batches in the first epoch; 0 = the fewest that fit
  // batch_size. More batches than batch_size needs is allowed, fewer is not
  // (the batch size is the memory bound). Later epochs follow batch_size.
  int first_epoch_batches = 0;
  // Shuffle each category before splitting it into batches.
  bool shuffle = true;
  // Seeds that shuffle (MCABE's own seed is in `mcabe`).
  uint64_t seed = 1;
  // Safety cap on epochs; hitting it is reported.
  int max_epochs = 50;
  // ψ(x, y) = ψ(y, x) (true for LMVG ψ and distances): the per-batch cache
  // stores one entry per unordered pair.
  bool symmetric_affinity = true;
  McabeOptions mcabe;  // options of every MCABE-core run

  Status Validate() const;
};

struct MiniBatchEpoch {
  int num_batches = 0;
  int input_elements = 0;
  int output_exemplars = 0;
  int largest_batch = 0;            // elements in the largest batch
  int64_t peak_cached_pairs = 0;    // most affinity pairs cached at once
  int64_t largest_table_bytes = 0;  // largest per-batch cache table allocated
  std::vector<McabeTrace> batch_traces;  // one per batch, in batch order
};

struct MiniBatchTrace {
  std::vector<MiniBatchEpoch> epochs;
  int64_t peak_cached_pairs = 0;  // over all epochs
  int64_t largest_table_bytes =
      0;  // largest per-batch cache table (one batch at a time)
  // The largest pair count one batch can hold: b(b-1)/2 for the largest
  // batch b (the cache is symmetric; ψ(x, x) is never asked).
  int64_t max_batch_pairs = 0;
  // False when an epoch could not shrink the set (every element kept) while
  // more than one batch was needed, or max_epochs was hit: the exemplars are
  // the last epoch's stack, not the output of a single-batch epoch.
  bool reached_single_batch = false;
  int64_t affinity_evaluations = 0;  // pairs computed by the source
};

struct MiniBatchResult {
  CategoryMembers exemplars;  // per category, ids ascending, each non-empty
  MiniBatchTrace trace;
};

// Offline mode (Fig. 8a–e).
Result<MiniBatchResult> RunMcabeOffline(AffinityProvider& source,
                                        const CategoryMembers& elements,
                                        const MiniBatchOptions& options = {},
                                        ThreadPool* pool = nullptr);

// Most exemplars of an incrementally grown dictionary unless told otherwise
// (the trainer and the service pass their own bound: TrainerOptions::
// max_vision_exemplars, learning.max_dictionary_size).
inline constexpr int kDefaultMaxDictionarySize = 5000;

struct OnlineMcabeOptions {
  // Most exemplars the dictionary may hold (all categories together); >= the
  // number of categories. Exceeding it triggers another epoch (§5.2).
  int max_dictionary_size = kDefaultMaxDictionarySize;
  MiniBatchOptions batching;  // batch size, seeds, MCABE options

  Status Validate() const;
};

// One AddBatch() call.
struct OnlineBatchReport {
  int batch_elements = 0;
  int batch_exemplars = 0;  // MCABE-core output for the new batch
  int stacked = 0;          // dictionary + batch exemplars
  int compression_epochs =
      0;                    // epochs run because `stacked` exceeded the limit
  int dictionary_size = 0;  // after this call
  int64_t peak_cached_pairs = 0;
};

// Online mode: the dictionary grows by batches and never exceeds its limit.
// `source` (and `pool`, if given) must outlive the object. Not thread-safe:
// one AddBatch() at a time.
class OnlineMcabe {
 public:
  static Result<OnlineMcabe> Create(
      AffinityProvider& source, int num_categories,
      const OnlineMcabeOptions& options = {},
      std::vector<std::string> category_names = {}, ThreadPool* pool = nullptr);

  // Starts from an existing dictionary (ids into the source, per category),
  // e.g. the exemplars of the version being retrained: the next batch is
  // stacked onto it (§5.2). Only before the first AddBatch; ids must be
  // distinct and inside the source. A dictionary beyond max_dictionary_size
  // is compressed by the next AddBatch.
  Status Seed(const CategoryMembers& dictionary);

  // Learns from `batch` (ids into the source, per category; a category may
  // be empty in a batch). On error the dictionary is unchanged. An id already
  // in the dictionary is INVALID_ARGUMENT; a dictionary that cannot be
  // brought within its limit is FAILED_PRECONDITION.
  Status AddBatch(const CategoryMembers& batch);

  // Empty categories until a batch brings their first elements.
  const CategoryMembers& dictionary() const { return dictionary_; }
  const std::vector<OnlineBatchReport>& history() const { return history_; }

 private:
  OnlineMcabe(AffinityProvider& source, int num_categories,
              const OnlineMcabeOptions& options, std::vector<std::string> names,
              ThreadPool* pool);

  AffinityProvider* source_;
  OnlineMcabeOptions options_;
  ThreadPool* pool_;
  CategoryMembers dictionary_;
  std::vector<OnlineBatchReport> history_;
  uint64_t epochs_run_ = 0;  // derives distinct seeds per epoch
};

}  // namespace roomcat::learning

#endif  // ROOMCAT_CORE_LEARNING_MINIBATCH_H_
