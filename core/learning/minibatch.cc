#include "core/learning/minibatch.h"

#include <algorithm>
#include <memory>
#include <string>

#include "core/common/options.h"
#include "core/learning/seeded_random.h"

namespace roomcat::learning {
namespace {

// The fewest batches that keep every batch within batch_size when category j
// contributes ceil(n_j / batches) elements to each (Fig. 8a: the i-th subset
// of every category forms the i-th batch).
int NumBatches(const std::vector<int>& counts, int batch_size) {
  const int max_count = *std::max_element(counts.begin(), counts.end());
  int lo = 1, hi = std::max(1, max_count);
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    int64_t size = 0;
    for (int c : counts) size += (c + mid - 1) / mid;
    if (size <= batch_size) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return lo;
}

int64_t PairsOf(int64_t b) { return b * (b - 1) / 2; }

// One epoch: split `current` into batches, run MCABE-core on each with its
// own affinity cache, stack the exemplars per category. Categories of
// `current` may be empty (online batches); a batch runs MCABE-core over the
// categories it actually holds.
Result<CategoryMembers> RunEpoch(AffinityProvider& source,
                                 const CategoryMembers& current,
                                 const MiniBatchOptions& options,
                                 uint64_t epoch, bool first_epoch,
                                 ThreadPool* pool, MiniBatchEpoch* report,
                                 MiniBatchTrace* trace) {
  const int k = current.num_categories();
  std::vector<int> counts(k);
  for (int j = 0; j < k; ++j)
    counts[j] = static_cast<int>(current.members[j].size());
  int num_batches = NumBatches(counts, options.batch_size);
  if (first_epoch && options.first_epoch_batches > num_batches) {
    // Never more batches than the largest category has elements: each batch
    // must hold at least one element.
    num_batches = std::min(options.first_epoch_batches,
                           *std::max_element(counts.begin(), counts.end()));
  }

  std::vector<std::vector<ElementId>> shuffled = current.members;
  if (options.shuffle) {
    SplitMix64 rng(DeriveSeed(options.seed, epoch + 1, 0));
    for (auto& m : shuffled) SeededShuffle(m, rng);
  }

  CategoryMembers stacked;
  stacked.names = current.names;
  stacked.members.resize(k);
  auto counter = std::make_shared<CachedPairCounter>();
  report->num_batches = num_batches;
  report->input_elements = current.total();

  for (int b = 0; b < num_batches; ++b) {
    CategoryMembers batch;
    std::vector<int>
        global_category;  // batch category -> category of `current`
    for (int j = 0; j < k; ++j) {
      const int64_t n = counts[j];
      const auto begin = shuffled[j].begin() + n * b / num_batches;
      const auto end = shuffled[j].begin() + n * (b + 1) / num_batches;
      if (begin == end) continue;
      std::vector<ElementId> chunk(begin, end);
      // Ascending ids: a one-batch run visits S_j exactly as MCABE-core would
      // on sorted input, whatever the shuffle.
      std::sort(chunk.begin(), chunk.end());
      batch.members.push_back(std::move(chunk));
      if (!current.names.empty()) batch.names.push_back(current.names[j]);
      global_category.push_back(j);
    }
    const int batch_elements = batch.total();
    report->largest_batch = std::max(report->largest_batch, batch_elements);
    trace->max_batch_pairs =
        std::max(trace->max_batch_pairs, PairsOf(batch_elements));

    McabeOptions mcabe = options.mcabe;
    mcabe.seed =
        DeriveSeed(options.mcabe.seed, epoch, static_cast<uint64_t>(b));
    // This batch's affinities live in `cache` and die with it.
    SubsetCachingAffinityProvider cache(source, batch.AllIds(),
                                        options.symmetric_affinity, counter);
    report->largest_table_bytes =
        std::max(report->largest_table_bytes, cache.table_bytes());
    Result<McabeResult> r = RunMcabeCore(cache, batch, mcabe, pool);
    if (!r.ok()) {
      return r.status().WithContext("mini-batch epoch " +
                                    std::to_string(epoch) + " batch " +
                                    std::to_string(b));
    }
    trace->affinity_evaluations += cache.stats().evaluations;
    for (size_t c = 0; c < global_category.size(); ++c) {
      auto& dst = stacked.members[global_category[c]];
      dst.insert(dst.end(), r->exemplars.members[c].begin(),
                 r->exemplars.members[c].end());
    }
    report->batch_traces.push_back(std::move(r->trace));
  }
  for (auto& m : stacked.members) std::sort(m.begin(), m.end());
  report->output_exemplars = stacked.total();
  report->peak_cached_pairs = counter->peak();
  trace->peak_cached_pairs =
      std::max(trace->peak_cached_pairs, counter->peak());
  trace->largest_table_bytes =
      std::max(trace->largest_table_bytes, report->largest_table_bytes);
  return stacked;
}

// Epochs until one covers the set in a single batch (Fig. 8e). `epoch_base`
// offsets the epoch numbers used for seeds.
Result<CategoryMembers> RunEpochsToSingleBatch(AffinityProvider& source,
                                               const CategoryMembers& elements,
                                               const MiniBatchOptions& options,
                                               uint64_t* epoch_counter,
                                               ThreadPool* pool,
                                               MiniBatchTrace* trace) {
  CategoryMembers current = elements;
  for (int e = 0; e < options.max_epochs; ++e) {
    MiniBatchEpoch report;
    RC_ASSIGN_OR_RETURN(CategoryMembers stacked,
                        RunEpoch(source, current, options, (*epoch_counter)++,
                                 /*first_epoch=*/e == 0, pool, &report, trace));
    const bool single = report.num_batches == 1;
    const bool shrank = stacked.total() < current.total();
    trace->epochs.push_back(std::move(report));
    current = std::move(stacked);
    if (single) {
      trace->reached_single_batch = true;
      return current;
    }
    if (!shrank) break;  // no epoch can ever reach a single batch now
  }
  trace->reached_single_batch = false;
  return current;
}

Status CheckBatchSize(const MiniBatchOptions& options, int num_categories) {
  if (options.batch_size < num_categories) {
    return InvalidArgumentError(
        "minibatch.batch_size must be >= the number of categories (" +
        std::to_string(num_categories) + "), got " +
        std::to_string(options.batch_size));
  }
  return Status::Ok();
}

}  // namespace

Status MiniBatchOptions::Validate() const {
  return FirstError(
      {CheckRange("minibatch.batch_size", batch_size, 2, 1e9),
       CheckRange("minibatch.first_epoch_batches", first_epoch_batches, 0, 1e9),
       CheckRange("minibatch.max_epochs", max_epochs, 1, 1e6),
       mcabe.Validate()});
}

Result<MiniBatchResult> RunMcabeOffline(AffinityProvider& source,
                                        const CategoryMembers& elements,
                                        const MiniBatchOptions& options,
                                        ThreadPool* pool) {
  RC_RETURN_IF_ERROR(options.Validate());
  RC_RETURN_IF_ERROR(
      ValidateMembers(elements, source.size(), "mini-batch MCABE"));
  RC_RETURN_IF_ERROR(CheckBatchSize(options, elements.num_categories()));
  MiniBatchResult result;
  uint64_t epochs = 0;
  RC_ASSIGN_OR_RETURN(result.exemplars,
                      RunEpochsToSingleBatch(source, elements, options, &epochs,
                                             pool, &result.trace));
  return result;
}

// ---- online ----

Status OnlineMcabeOptions::Validate() const {
  return FirstError({CheckRange("online_mcabe.max_dictionary_size",
                                max_dictionary_size, 1, 1e9),
                     batching.Validate()});
}

Result<OnlineMcabe> OnlineMcabe::Create(AffinityProvider& source,
                                        int num_categories,
                                        const OnlineMcabeOptions& options,
                                        std::vector<std::string> category_names,
                                        ThreadPool* pool) {
  RC_RETURN_IF_ERROR(options.Validate());
  if (num_categories < 1) {
    return InvalidArgumentError(
        "online MCABE: need at least one category, got " +
        std::to_string(num_categories));
  }
  if (!category_names.empty() &&
      static_cast<int>(category_names.size()) != num_categories) {
    return InvalidArgumentError(
        "online MCABE: " + std::to_string(category_names.size()) +
        " names for " + std::to_string(num_categories) + " categories");
  }
  if (options.max_dictionary_size < num_categories) {
    return InvalidArgumentError(
        "online_mcabe.max_dictionary_size must be >= the number of categories "
        "(" +
        std::to_string(num_categories) + "), got " +
        std::to_string(options.max_dictionary_size));
  }
  RC_RETURN_IF_ERROR(CheckBatchSize(options.batching, num_categories));
  return OnlineMcabe(source, num_categories, options, std::move(category_names),
                     pool);
}

OnlineMcabe::OnlineMcabe(AffinityProvider& source, int num_categories,
                         const OnlineMcabeOptions& options,
                         std::vector<std::string> names, ThreadPool* pool)
    : source_(&source), options_(options), pool_(pool) {
  dictionary_.members.resize(num_categories);
  dictionary_.names = std::move(names);
}

Status OnlineMcabe::Seed(const CategoryMembers& dictionary) {
  const int k = dictionary_.num_categories();
  if (!history_.empty() || dictionary_.total() > 0) {
    return FailedPreconditionError("online MCABE: Seed() after the dictionary was started");
  }
  if (dictionary.num_categories() != k) {
    return InvalidArgumentError("online MCABE: seed dictionary has " +
                                std::to_string(dictionary.num_categories()) +
                                " categories, expected " + std::to_string(k));
  }
  std::vector<char> seen(source_->size(), 0);
  for (int j = 0; j < k; ++j) {
    for (ElementId id : dictionary.members[j]) {
      if (id < 0 || id >= source_->size()) {
        return InvalidArgumentError("online MCABE: seed dictionary " + dictionary_.Label(j) +
                                    " has element id " + std::to_string(id) +
                                    " outside the affinity provider's [0, " +
                                    std::to_string(source_->size()) + ")");
      }
      if (seen[id]) {
        return InvalidArgumentError("online MCABE: element id " + std::to_string(id) +
                                    " is twice in the seed dictionary");
      }
      seen[id] = 1;
    }
  }
  for (int j = 0; j < k; ++j) {
    dictionary_.members[j] = dictionary.members[j];
    std::sort(dictionary_.members[j].begin(), dictionary_.members[j].end());
  }
  return Status::Ok();
}

Status OnlineMcabe::AddBatch(const CategoryMembers& batch) {
  const int k = dictionary_.num_categories();
  if (batch.num_categories() != k) {
    return InvalidArgumentError("online MCABE: batch has " +
                                std::to_string(batch.num_categories()) +
                                " categories, expected " + std::to_string(k));
  }
  if (batch.total() == 0)
    return InvalidArgumentError("online MCABE: batch has no elements");
  std::vector<char> seen(source_->size(), 0);
  for (const auto& m : dictionary_.members) {
    for (ElementId id : m) seen[id] = 1;
  }
  for (int j = 0; j < k; ++j) {
    for (ElementId id : batch.members[j]) {
      if (id < 0 || id >= source_->size()) {
        return InvalidArgumentError(
            "online MCABE: batch " + dictionary_.Label(j) + " has element id " +
            std::to_string(id) + " outside the affinity provider's [0, " +
            std::to_string(source_->size()) + ")");
      }
      if (seen[id]) {
        return InvalidArgumentError(
            "online MCABE: element id " + std::to_string(id) +
            " is already in the dictionary or twice in the batch");
      }
      seen[id] = 1;
    }
  }

  OnlineBatchReport report;
  report.batch_elements = batch.total();
  CategoryMembers named = batch;
  named.names = dictionary_.names;
  // The new batch → MCABE-core (more epochs only if it exceeds the batch size).
  MiniBatchTrace trace;
  uint64_t epochs = epochs_run_;
  RC_ASSIGN_OR_RETURN(CategoryMembers batch_exemplars,
                      RunEpochsToSingleBatch(*source_, named, options_.batching,
                                             &epochs, pool_, &trace));
  report.batch_exemplars = batch_exemplars.total();

  // Stack with the current dictionary (§5.2).
  CategoryMembers stacked = dictionary_;
  for (int j = 0; j < k; ++j) {
    auto& m = stacked.members[j];
    m.insert(m.end(), batch_exemplars.members[j].begin(),
             batch_exemplars.members[j].end());
    std::sort(m.begin(), m.end());
  }
  report.stacked = stacked.total();

  // Too large: another epoch, until the limit holds.
  while (stacked.total() > options_.max_dictionary_size) {
    MiniBatchEpoch epoch_report;
    RC_ASSIGN_OR_RETURN(
        CategoryMembers smaller,
        RunEpoch(*source_, stacked, options_.batching, epochs++,
                 /*first_epoch=*/false, pool_, &epoch_report, &trace));
    ++report.compression_epochs;
    if (smaller.total() >= stacked.total()) {
      return FailedPreconditionError(
          "online MCABE: the dictionary cannot be brought within "
          "max_dictionary_size = " +
          std::to_string(options_.max_dictionary_size) +
          ": an epoch kept all " + std::to_string(stacked.total()) +
          " exemplars; the dictionary is unchanged");
    }
    stacked = std::move(smaller);
  }
  report.dictionary_size = stacked.total();
  report.peak_cached_pairs = trace.peak_cached_pairs;
  dictionary_ = std::move(stacked);
  epochs_run_ = epochs;
  history_.push_back(report);
  return Status::Ok();
}

}  // namespace roomcat::learning
