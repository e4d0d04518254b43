#ifndef ROOMCAT_CORE_EVAL_PSI_CACHE_H_
#define ROOMCAT_CORE_EVAL_PSI_CACHE_H_

// All pairwise affinities ψ of a dataset's LMVGs, computed once and reused by
// every fold and experiment (SPEC §11), persisted so that an interrupted run
// resumes where it stopped.
//
// File format version 2 (little-endian): an 8-byte magic "RCPSI\0\0\2", the
// 64-bit fingerprint of the ψ definition (matching options), then fixed-size
// records {u64 hash_lo, u64 hash_hi, f64 psi, f64 score, u32 crc32 of the
// preceding 32 bytes}, keyed by the two graphs' content hashes (lmvg_hash.h)
// in ascending order, so a record stays valid whatever order or subset of
// graphs asks for it. `score` is the raw matching score x*ᵀ M x*, so that
// every normalisation of ψ (matching::PsiNormalization) can be derived from
// the cache without matching again. Version 1 files (magic ...\1, records
// without score) are stale: they are emptied and recomputed.
// Records are appended and flushed in small groups. On load, the file is read
// up to the first short or corrupt record; everything from there on is cut
// off and recomputed: a torn write can cost work, never a wrong ψ.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/common/status.h"
#include "core/common/thread_pool.h"

namespace roomcat::eval {

struct PsiCacheOptions {
  int flush_every =
      32;  // records per write + flush (smaller: less lost on a kill)
  Status Validate() const;
};

struct PsiCacheLoadReport {
  int64_t records = 0;         // valid records read
  int64_t dropped_bytes = 0;   // torn or corrupt tail cut off
  bool stale_version = false;  // an older format: emptied, recomputed
};

struct PsiMatrixReport {
  int64_t pairs = 0;      // distinct pairs the matrix needed (incl. diagonal)
  int64_t from_file = 0;  // of which already in the file
  int64_t computed = 0;   // computed now (and appended)
  PsiCacheLoadReport load;
};

// 64-bit FNV-1a of a string (the fingerprint of a ψ definition).
uint64_t Fingerprint(std::string_view text);

struct PairKey {
  uint64_t lo = 0, hi = 0;  // content hashes, lo <= hi
  friend bool operator==(const PairKey& a, const PairKey& b) {
    return a.lo == b.lo && a.hi == b.hi;
  }
};
struct PairKeyHash {
  size_t operator()(const PairKey& k) const {
    return k.lo * 0x9E3779B97F4A7C15ull ^ k.hi;
  }
};
PairKey MakePairKey(uint64_t a, uint64_t b);
// One pair's cached values: ψ as defined by the fingerprinted options, and
// the raw score it was normalised from.
struct PsiValue {
  double psi = 0;
  double score = 0;
  friend bool operator==(const PsiValue& a, const PsiValue& b) {
    return a.psi == b.psi && a.score == b.score;
  }
};
using PsiRecords = std::unordered_map<PairKey, PsiValue, PairKeyHash>;

// The file's records. NOT_FOUND-free: a missing file is an empty cache.
// FAILED_PRECONDITION when the file belongs to another fingerprint (its
// name should differ; see PsiCacheFileName); DATA_LOSS when the header is
// unreadable garbage. Cuts a torn tail off the file (the file shrinks); an
// older format version is emptied (report->stale_version).
Result<PsiRecords> LoadPsiCache(const std::filesystem::path& path,
                                uint64_t fingerprint,
                                PsiCacheLoadReport* report);

// "psi-<fingerprint hex>.bin": different ψ definitions never share a file.
std::string PsiCacheFileName(uint64_t fingerprint);

// ψ and score of elements i, j (indices into `hashes`); must be
// thread-safe. Both must be finite.
using PsiFn = std::function<Result<PsiValue>(int, int)>;
// (pairs done, pairs to do) after each flushed group.
using PsiProgress = std::function<void(int64_t, int64_t)>;

struct PsiMatrices {
  std::vector<double> psi;    // n×n, row-major, symmetric, diagonal included
  std::vector<double> score;  // the same layout: the raw scores
};

// The full n×n ψ and score matrices of the elements with the given content
// hashes: pairs found in `path` are read, the others computed on `pool`
// (null: calling thread) and appended. Equal hashes are one graph (ψ
// computed once).
Result<PsiMatrices> PsiMatrix(const std::vector<uint64_t>& hashes,
                              const PsiFn& psi,
                              const std::filesystem::path& path,
                              uint64_t fingerprint,
                              const PsiCacheOptions& options, ThreadPool* pool,
                              const PsiProgress& progress = nullptr,
                              PsiMatrixReport* report = nullptr);

}  // namespace roomcat::eval

#endif  // ROOMCAT_CORE_EVAL_PSI_CACHE_H_
