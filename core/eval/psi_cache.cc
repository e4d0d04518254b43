#include "core/eval/psi_cache.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>

#include "core/common/options.h"

namespace roomcat::eval {
namespace {

// The last magic byte is the format version.
constexpr std::array<char, 8> kMagic = {'R', 'C',  'P',  'S',
                                        'I', '\0', '\0', '\2'};
constexpr size_t kHeaderBytes = 16;
constexpr size_t kPayloadBytes = 32;
constexpr size_t kRecordBytes = kPayloadBytes + 4;

void PutU64(unsigned char* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
uint64_t GetU64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}
uint32_t Crc(const unsigned char* p, size_t n) {
  return static_cast<uint32_t>(crc32(0L, p, static_cast<uInt>(n)));
}

void PutF64(unsigned char* p, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  PutU64(p, bits);
}
double GetF64(const unsigned char* p) {
  const uint64_t bits = GetU64(p);
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

void EncodeRecord(const PairKey& k, const PsiValue& v, unsigned char* out) {
  PutU64(out, k.lo);
  PutU64(out + 8, k.hi);
  PutF64(out + 16, v.psi);
  PutF64(out + 24, v.score);
  const uint32_t crc = Crc(out, kPayloadBytes);
  for (int i = 0; i < 4; ++i)
    out[kPayloadBytes + i] = static_cast<unsigned char>(crc >> (8 * i));
}

// False when the record's checksum or values are bad.
bool DecodeRecord(const unsigned char* in, PairKey* k, PsiValue* v) {
  uint32_t crc = 0;
  for (int i = 0; i < 4; ++i)
    crc |= static_cast<uint32_t>(in[kPayloadBytes + i]) << (8 * i);
  if (crc != Crc(in, kPayloadBytes)) return false;
  k->lo = GetU64(in);
  k->hi = GetU64(in + 8);
  v->psi = GetF64(in + 16);
  v->score = GetF64(in + 24);
  return k->lo <= k->hi && std::isfinite(v->psi) && std::isfinite(v->score);
}

// An earlier version of this format: same magic up to the version byte.
bool IsOlderVersion(const unsigned char* header) {
  return std::memcmp(header, kMagic.data(), kMagic.size() - 1) == 0 &&
         header[kMagic.size() - 1] >= 1 &&
         header[kMagic.size() - 1] <
             static_cast<unsigned char>(kMagic[kMagic.size() - 1]);
}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

}  // namespace

Status PsiCacheOptions::Validate() const {
  if (flush_every < 1)
    return InvalidArgumentError("psi_cache.flush_every must be >= 1");
  return Status::Ok();
}

uint64_t Fingerprint(std::string_view text) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

PairKey MakePairKey(uint64_t a, uint64_t b) {
  return a <= b ? PairKey{a, b} : PairKey{b, a};
}

std::string PsiCacheFileName(uint64_t fingerprint) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "psi-%016llx.bin",
                static_cast<unsigned long long>(fingerprint));
  return buf;
}

Result<PsiRecords> LoadPsiCache(const std::filesystem::path& path,
                                uint64_t fingerprint,
                                PsiCacheLoadReport* report) {
  PsiCacheLoadReport local;
  PsiCacheLoadReport& rep = report ? *report : local;
  rep = {};
  PsiRecords records;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return records;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec)
    return DataLossError("cannot stat ψ cache " + path.string() + ": " +
                         ec.message());
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) return DataLossError("cannot open ψ cache " + path.string());
  unsigned char header[kHeaderBytes];
  size_t good = 0;
  if (size >= kHeaderBytes &&
      std::fread(header, 1, kHeaderBytes, f.get()) == kHeaderBytes) {
    if (IsOlderVersion(header)) {
      // Records without the raw score: recompute everything (the file is
      // emptied below and rewritten with the current header).
      f.reset();
      rep.stale_version = true;
      rep.dropped_bytes = static_cast<int64_t>(size);
      std::filesystem::resize_file(path, 0, ec);
      if (ec)
        return DataLossError("cannot empty stale ψ cache " + path.string() +
                             ": " + ec.message());
      return records;
    }
    if (std::memcmp(header, kMagic.data(), kMagic.size()) != 0) {
      return DataLossError(path.string() +
                           " is not a roomcat ψ cache (bad magic)");
    }
    if (GetU64(header + 8) != fingerprint) {
      return FailedPreconditionError(
          path.string() +
          " holds ψ of other matching options (fingerprint mismatch)");
    }
    good = kHeaderBytes;
    unsigned char rec[kRecordBytes];
    while (std::fread(rec, 1, kRecordBytes, f.get()) == kRecordBytes) {
      PairKey k;
      PsiValue v;
      if (!DecodeRecord(rec, &k, &v)) break;
      records[k] = v;
      good += kRecordBytes;
      ++rep.records;
    }
  }
  f.reset();
  if (good < size) {
    // A torn or corrupt tail (or a header cut short): drop it, it is
    // recomputed.
    rep.dropped_bytes = static_cast<int64_t>(size - good);
    std::filesystem::resize_file(path, good, ec);
    if (ec)
      return DataLossError("cannot truncate ψ cache " + path.string() + ": " +
                           ec.message());
  }
  return records;
}

Result<PsiMatrices> PsiMatrix(const std::vector<uint64_t>& hashes,
                              const PsiFn& psi,
                              const std::filesystem::path& path,
                              uint64_t fingerprint,
                              const PsiCacheOptions& options, ThreadPool* pool,
                              const PsiProgress& progress,
                              PsiMatrixReport* report) {
  RC_RETURN_IF_ERROR(options.Validate());
  PsiMatrixReport local;
  PsiMatrixReport& rep = report ? *report : local;
  rep = {};
  RC_ASSIGN_OR_RETURN(PsiRecords records,
                      LoadPsiCache(path, fingerprint, &rep.load));

  const int n = static_cast<int>(hashes.size());
  // One representative (i, j) per distinct key still missing.
  std::vector<std::pair<int, int>> todo;
  {
    PsiRecords seen;
    for (int i = 0; i < n; ++i) {
      for (int j = i; j < n; ++j) {
        const PairKey k = MakePairKey(hashes[i], hashes[j]);
        if (seen.emplace(k, PsiValue{}).second) {
          ++rep.pairs;
          if (records.count(k)) {
            ++rep.from_file;
          } else {
            todo.emplace_back(i, j);
          }
        }
      }
    }
  }

  if (!todo.empty()) {
    const bool fresh =
        !std::filesystem::exists(path) || std::filesystem::file_size(path) == 0;
    if (!path.parent_path().empty())
      std::filesystem::create_directories(path.parent_path());
    File out(std::fopen(path.c_str(), "ab"));
    if (!out) return InternalError("cannot append to ψ cache " + path.string());
    if (fresh) {
      unsigned char header[kHeaderBytes];
      std::memcpy(header, kMagic.data(), kMagic.size());
      PutU64(header + 8, fingerprint);
      if (std::fwrite(header, 1, kHeaderBytes, out.get()) != kHeaderBytes ||
          std::fflush(out.get()) != 0) {
        return InternalError("cannot write ψ cache header to " + path.string());
      }
    }
    const size_t group = static_cast<size_t>(options.flush_every);
    const size_t groups = (todo.size() + group - 1) / group;
    std::mutex mutex;  // guards records, out, done, first_error
    Status first_error;
    int64_t done = 0;
    ParallelFor(pool, groups, [&](size_t g) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!first_error.ok()) return;
      }
      const size_t begin = g * group,
                   end = std::min(todo.size(), begin + group);
      std::vector<unsigned char> bytes((end - begin) * kRecordBytes);
      std::vector<std::pair<PairKey, PsiValue>> values;
      for (size_t t = begin; t < end; ++t) {
        auto [i, j] = todo[t];
        Result<PsiValue> v = psi(i, j);
        Status s = v.ok() && !(std::isfinite(v->psi) && std::isfinite(v->score))
                       ? InternalError("ψ or its score is not finite")
                       : v.status();
        if (!s.ok()) {
          std::lock_guard<std::mutex> lock(mutex);
          if (first_error.ok()) {
            first_error = s.WithContext("ψ of elements " + std::to_string(i) +
                                        " and " + std::to_string(j));
          }
          return;
        }
        const PairKey k = MakePairKey(hashes[i], hashes[j]);
        EncodeRecord(k, *v, bytes.data() + (t - begin) * kRecordBytes);
        values.emplace_back(k, *v);
      }
      std::lock_guard<std::mutex> lock(mutex);
      if (std::fwrite(bytes.data(), 1, bytes.size(), out.get()) !=
              bytes.size() ||
          std::fflush(out.get()) != 0) {
        if (first_error.ok())
          first_error = InternalError("cannot append to " + path.string());
        return;
      }
      for (auto& [k, v] : values) records[k] = v;
      done += static_cast<int64_t>(values.size());
      rep.computed = done;
      if (progress) progress(done, static_cast<int64_t>(todo.size()));
    });
    RC_RETURN_IF_ERROR(first_error);
  }

  PsiMatrices out;
  out.psi.resize(static_cast<size_t>(n) * n);
  out.score.resize(static_cast<size_t>(n) * n);
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < n; ++j) {
      const PsiValue& v = records.at(MakePairKey(hashes[i], hashes[j]));
      for (size_t at :
           {static_cast<size_t>(i) * n + j, static_cast<size_t>(j) * n + i}) {
        out.psi[at] = v.psi;
        out.score[at] = v.score;
      }
    }
  }
  return out;
}

}  // namespace roomcat::eval
