// The fast solver. Same algorithm as the reference (ipfp.h); only M·x
// differs, and it never materializes the (n1·n2)² matrix:
//
// * Exact mode. f2 depends only on the two *unordered* edges {i1, j1} and
//   {i2, j2}: M[(i1,i2),(j1,j2)] = M[(j1,j2),(i1,i2)] = M[(i1,j2),(j1,i2)] =
//   F[{i1,j1}][{i2,j2}]. The f2 values are computed once per unordered edge
//   pair (|E1|·|E2|, a quarter of M) with a vectorized exp over
//   structure-of-arrays edge attributes and stored once: one upper triangle
//   per G1 edge (BlockLayout), so every stored float serves four products of
//   M·x (BlockProductRows / BlockProductGroups). The table is written without
//   zero-filling, in huge pages, and its buffer is kept per thread for the
//   next match when small (page faults and the memset of the earlier
//   full-square table were 2/3 of the time at 100 nodes). IPFP's M·b
//   recomputes the few f2 values it needs instead of gathering them.
//   Accumulation is in double across blocks. See tests/bench/RESULTS.md.
// * Pruned mode (options.pruning). Each node keeps only its
//   candidates_per_node best partners ranked by an approximate M·1 (edge
//   histograms per node and f2 at histogram-bin centres), and M restricted to
//   those assignments is stored densely in float.
//
// Diagonal (f1) and ρ entries are kept in double, exactly as the reference.

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <new>
#include <numbers>
#include <string>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "core/matching/fast_exp.h"
#include "core/matching/graph_matcher.h"
#include "core/matching/linear_assignment.h"

namespace roomcat::matching {
namespace {

// Function multi-versioning: x86-64-v4 (AVX-512: 16-lane F2Row exps) or
// x86-64-v3 (AVX2 + FMA) where the CPU has it, baseline x86-64 otherwise,
// chosen at load time (the binary stays portable). The clones may differ in
// float rounding of M·x, never in how ψ is scored. Not under a sanitizer: the
// IFUNC resolver runs while ld.so relocates the program, before the sanitizer
// runtime is initialised, and GCC instruments it — a TSan build segfaulted
// before main (deploy/sanitize.sh tsan, issue 10). A gcc TSan build
// undefines __SANITIZE_THREAD__ and defines ROOMCAT_TSAN (CMakeLists.txt).
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__) && \
    !defined(__SANITIZE_THREAD__) && !defined(ROOMCAT_TSAN) && !defined(__SANITIZE_ADDRESS__)
#define ROOMCAT_SIMD_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define ROOMCAT_SIMD_CLONES
#endif

// Edge attributes of one graph, unordered pairs i < j in row-major order.
struct EdgeArrays {
  std::vector<float> d, inv_d, angle, vis;
};

EdgeArrays UnorderedEdges(const GraphGeometry& g) {
  EdgeArrays e;
  const std::size_t m =
      g.n < 2 ? 0 : static_cast<std::size_t>(g.n) * (g.n - 1) / 2;
  e.d.reserve(m), e.inv_d.reserve(m), e.angle.reserve(m), e.vis.reserve(m);
  for (int i = 0; i < g.n; ++i) {
    for (int j = i + 1; j < g.n; ++j) {
      const float d = static_cast<float>(g.D(i, j));
      e.d.push_back(d);
      e.inv_d.push_back(
          1.0f / std::max(d, FLT_MIN));  // 1/max(D1,D2) = min(1/D1, 1/D2)
      e.angle.push_back(static_cast<float>(g.A(i, j)));
      e.vis.push_back(g.V(i, j) ? 1.0f : 0.0f);
    }
  }
  return e;
}

struct F2Params {
  float neg_half_inv_sd2;  // −1 / (2 σ_D²)
  float neg_half_inv_sa2;  // −1 / (2 σ_α²)
};

F2Params MakeF2Params(const MatchingOptions& o) {
  return {static_cast<float>(-0.5 / (o.sigma_d * o.sigma_d)),
          static_cast<float>(-0.5 / (o.sigma_alpha * o.sigma_alpha))};
}

// out[k] = mask[k] · f2(edge (d1, inv1, a1, v1), edge k of the arrays),
// k < count (mask 0 for the padding of the table layout, 1 elsewhere).
ROOMCAT_SIMD_CLONES
void F2Row(float d1, float inv1, float a1, float v1, const float* __restrict d2,
           const float* __restrict inv2, const float* __restrict a2,
           const float* __restrict v2, const float* __restrict mask,
           std::size_t count, F2Params p, float* __restrict out) {
  for (std::size_t k = 0; k < count; ++k) {
    const float rel = (d1 - d2[k]) * std::min(inv1, inv2[k]);
    const float da = a1 - a2[k];
    const float same = mask[k] * (1.0f - std::abs(v1 - v2[k]));
    out[k] = same * 0.5f *
             (FastExpNonPositive(rel * rel * p.neg_half_inv_sd2) +
              FastExpNonPositive(da * da * p.neg_half_inv_sa2));
  }
}

// Eight floats, one AVX2 register (two SSE registers in the baseline clone).
// may_alias: loaded straight from float arrays, like the intrinsics' types.
typedef float Float8 __attribute__((vector_size(32), __may_alias__));
constexpr int kLanes = 8;

// Layout of one table block: the strict upper triangle of the symmetric
// n2 x n2 block K (zero diagonal), in groups of kGroupRows rows; row i2 is
// stored from column 8⌊i2/8⌋ to column n2 − 1, zeros where j2 <= i2, and the
// last group is filled up with zero rows. Row starts line up with whole
// vectors of x and y, so those loads and stores are aligned, and the rows of
// a group share them (one load/store of y per vector and group, not per
// row); the table loads are unaligned and the last vector of a row, which
// runs into the next row, is masked. ~15 % more floats than a tight triangle
// at 100 nodes, half of a full square.
constexpr int kGroupRows = 4;

struct BlockLayout {
  explicit BlockLayout(int n2_in)
      : n2(n2_in), padded((n2_in + kLanes - 1) / kLanes * kLanes) {
    rows = n2 < 2 ? 0 : (n2 - 1 + kGroupRows - 1) / kGroupRows * kGroupRows;
    for (int i2 = 0; i2 < rows; ++i2) {
      start.push_back(i2 / kLanes * kLanes);
      offset.push_back(floats);
      floats += static_cast<std::size_t>(n2 - start.back());
    }
  }
  int n2;
  int padded;                       // n2 rounded up to whole vectors
  int rows = 0;                     // stored rows, a multiple of kGroupRows
  std::vector<int> start;           // first stored column of row i2
  std::vector<std::size_t> offset;  // of row i2 within the block
  std::size_t floats = 0;           // per block
};

typedef std::int32_t Int8 __attribute__((vector_size(32)));
// An unaligned view of eight floats.
typedef float Float8U __attribute__((vector_size(32), __may_alias__, aligned(4)));

// The M·x contributions of one table block K (G1 edge {i1, j1}; K[i2][j2] =
// f2 of that edge and G2 edge {i2, j2}), stored as BlockLayout says: every
// stored value serves four products,
//   y[i1,i2] += K x[j1,j2] and y[i1,j2] += K x[j1,i2]   (ya, xb)
//   y[j1,i2] += K x[i1,j2] and y[j1,j2] += K x[i1,i2]   (yb, xa).
// x rows and the scratch ta, tb, da, db have layout.padded entries, aligned;
// up to 7 floats past the block's end are read (and masked). Sums within the
// block are in float (at most n2 terms per output, as the dense block rows
// were); blocks add up in double.
// kRows rows at a time share each load and store of x and y: faster while
// the table is in cache (compute-bound, 33 x 33: ~2.1 -> ~1.7 ms); one row
// at a time streams the table in order, faster once it is memory-bound (100 x
// 100: ~142 -> ~127 ms). Both add the same products in the same order, so
// they give bit-identical y. MatchingOptions::grouped_kernel_max_table_bytes
// chooses.
template <int kRows>
[[gnu::always_inline]] inline void BlockProductImpl(
    const float* __restrict k, const BlockLayout& layout,
    const float* __restrict xa, const float* __restrict xb,
    double* __restrict ya, double* __restrict yb, float* __restrict ta,
    float* __restrict tb, float* __restrict da, float* __restrict db) {
  const int n2 = layout.n2;
  // Vector views (no helper functions: passing Float8 by value would change
  // the ABI between the clones).
  const auto* xav = reinterpret_cast<const Float8*>(xa);
  const auto* xbv = reinterpret_cast<const Float8*>(xb);
  auto* tav = reinterpret_cast<Float8*>(ta);
  auto* tbv = reinterpret_cast<Float8*>(tb);
  const Float8 zero = {};
  const int full = n2 / kLanes;  // vectors wholly inside columns [0, n2)
  const Int8 lanes = {0, 1, 2, 3, 4, 5, 6, 7};
  const Int8 tail_mask = lanes < (n2 - full * kLanes);
  for (int v = 0; v < layout.padded / kLanes; ++v) tav[v] = tbv[v] = zero;
  for (int g = 0; g < layout.rows; g += kRows) {
    const int s = layout.start[g];  // the same for the whole group
    const std::size_t len = static_cast<std::size_t>(n2 - s);
    // row r, vector v: K[g+r][8v … 8v+7] = base[r * len + 8v]
    const float* base = k + layout.offset[g] - s;
    Float8 sa[kRows], sb[kRows], bxa[kRows], bxb[kRows];
    for (int r = 0; r < kRows; ++r) {
      sa[r] = sb[r] = zero;
      // x is zero past n2, so the zero rows filling the last group read 0.
      bxa[r] = zero + xa[g + r];
      bxb[r] = zero + xb[g + r];
    }
    int v = s / kLanes;
    for (; v < full; ++v) {
      const Float8 xv_a = xav[v], xv_b = xbv[v];
      Float8 t_a = tav[v], t_b = tbv[v];
      for (int r = 0; r < kRows; ++r) {
        const Float8 w = *reinterpret_cast<const Float8U*>(
            base + r * len + static_cast<std::size_t>(v) * kLanes);
        sa[r] += w * xv_b;
        sb[r] += w * xv_a;
        t_a += w * bxb[r];
        t_b += w * bxa[r];
      }
      tav[v] = t_a;
      tbv[v] = t_b;
    }
    if (v * kLanes < n2) {  // the partial last vector: mask the next row off
      const Float8 xv_a = xav[v], xv_b = xbv[v];
      Float8 t_a = tav[v], t_b = tbv[v];
      for (int r = 0; r < kRows; ++r) {
        const Float8 w = reinterpret_cast<Float8>(
            reinterpret_cast<Int8>(static_cast<Float8>(
                *reinterpret_cast<const Float8U*>(
                    base + r * len + static_cast<std::size_t>(v) * kLanes))) &
            tail_mask);
        sa[r] += w * xv_b;
        sb[r] += w * xv_a;
        t_a += w * bxb[r];
        t_b += w * bxa[r];
      }
      tav[v] = t_a;
      tbv[v] = t_b;
    }
    // Lane sums of sa and sb per row. They go to separate arrays: a scalar
    // store into ta would be re-read by a later vector load and stall store
    // forwarding.
    for (int r = 0; r < kRows; ++r) {
      Float8 h =
          __builtin_shufflevector(sa[r], sb[r], 0, 1, 2, 3, 8, 9, 10, 11) +
          __builtin_shufflevector(sa[r], sb[r], 4, 5, 6, 7, 12, 13, 14, 15);
      h += __builtin_shufflevector(h, h, 2, 3, 0, 1, 6, 7, 4, 5);
      h += __builtin_shufflevector(h, h, 1, 0, 3, 2, 5, 4, 7, 6);
      da[g + r] = h[0];
      db[g + r] = h[4];
    }
  }
  da[n2 - 1] = db[n2 - 1] = 0.0f;
  for (int j2 = 0; j2 < n2; ++j2) {
    ya[j2] += ta[j2] + da[j2];
    yb[j2] += tb[j2] + db[j2];
  }
}

ROOMCAT_SIMD_CLONES
void BlockProductRows(const float* __restrict k, const BlockLayout& layout,
                      const float* __restrict xa, const float* __restrict xb,
                      double* __restrict ya, double* __restrict yb,
                      float* __restrict ta, float* __restrict tb,
                      float* __restrict da, float* __restrict db) {
  BlockProductImpl<1>(k, layout, xa, xb, ya, yb, ta, tb, da, db);
}

ROOMCAT_SIMD_CLONES
void BlockProductGroups(const float* __restrict k, const BlockLayout& layout,
                        const float* __restrict xa, const float* __restrict xb,
                        double* __restrict ya, double* __restrict yb,
                        float* __restrict ta, float* __restrict tb,
                        float* __restrict da, float* __restrict db) {
  BlockProductImpl<kGroupRows>(k, layout, xa, xb, ya, yb, ta, tb, da, db);
}

// y = Mq · xq for a dense symmetric float matrix, double accumulation.
ROOMCAT_SIMD_CLONES
void DenseProduct(const float* __restrict m, std::size_t n,
                  const double* __restrict x, double* __restrict y) {
  for (std::size_t p = 0; p < n; ++p) {
    const float* row = m + p * n;
    double s = 0;
#pragma omp simd reduction(+ : s)
    for (std::size_t q = 0; q < n; ++q) s += static_cast<double>(row[q]) * x[q];
    y[p] = s;
  }
}

struct SparseEntry {
  std::int64_t a, b;
  double w;
};

// f1 on the diagonal and the ρ entries of the model, in double.
void DiagonalAndRho(const AffinityModel& model, std::vector<double>* diag,
                    std::vector<SparseEntry>* rho) {
  const int n1 = model.n1(), n2 = model.n2();
  diag->resize(static_cast<std::size_t>(model.num_assignments()));
  for (int i1 = 0; i1 < n1; ++i1) {
    for (int i2 = 0; i2 < n2; ++i2) {
      (*diag)[static_cast<std::size_t>(i1) * n2 + i2] =
          model.Entry(i1, i2, i1, i2);
    }
  }
  if (n2 <= n1)
    return;  // ρ only for the larger graph; canonical order puts it second
  for (int i2 = 0; i2 < n2; ++i2) {
    for (int j2 = 0; j2 < n2; ++j2) {
      if (i2 == j2 || model.g2().D(i2, j2) > model.options().merge_radius)
        continue;
      for (int i1 = 0; i1 < n1; ++i1) {
        const double w = model.RhoG2(i1, i2, j2);
        if (w != 0) {
          rho->push_back({static_cast<std::int64_t>(i1) * n2 + i2,
                          static_cast<std::int64_t>(i1) * n2 + j2, w});
        }
      }
    }
  }
}

// Float storage, never zero-filled (every entry is written before it is
// read), 64-byte aligned and, from 2 MB up on Linux, backed by transparent
// huge pages: at 100 x 100 nodes the table is ~110 MB, and zero-filling plus
// faulting it in 4 KB pages cost more than all products on it together
// (perf, tests/bench/RESULTS.md).
//
// With `retain_bytes` > 0 a buffer of at most that size is taken from and
// given back to a one-slot cache of the calling thread instead of the
// allocator: in the batch API (one dictionary graph after another, tables of
// a few MB) the page faults of fresh tables were ~20 % of the time and
// serialize threads on the process's memory map. Match never nests on one
// thread, so one slot per thread suffices.
class TableBuffer {
 public:
  explicit TableBuffer(std::size_t count, std::size_t retain_bytes = 0)
      : count_(count), retain_bytes_(retain_bytes) {
    if (count == 0) return;
    const std::size_t bytes = count * sizeof(float);
    if (bytes <= retain_bytes_ && slot_.bytes >= bytes) {
      data_ = slot_.data;
      bytes_ = slot_.bytes;
      slot_.data = nullptr;
      slot_.bytes = 0;
      return;
    }
    // A buffer that may be kept is rounded up to a power of two, so that a
    // run of growing graph sizes reallocates a few times, not every time.
    const std::size_t want =
        bytes <= retain_bytes_ ? std::min(retain_bytes_, std::bit_ceil(bytes))
                               : bytes;
    const std::size_t align = want >= kHugePage ? kHugePage : 64;
    bytes_ = (want + align - 1) / align * align;
    data_ = static_cast<float*>(std::aligned_alloc(align, bytes_));
    if (data_ == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    // Advice only: without THP the buffer still works with small pages.
    if (align == kHugePage) madvise(data_, bytes_, MADV_HUGEPAGE);
#endif
  }
  ~TableBuffer() {
    if (data_ != nullptr && bytes_ <= retain_bytes_ && bytes_ > slot_.bytes) {
      std::swap(data_, slot_.data);  // keep the larger buffer
      slot_.bytes = bytes_;
    }
    std::free(data_);
  }
  TableBuffer(const TableBuffer&) = delete;
  TableBuffer& operator=(const TableBuffer&) = delete;

  float* data() { return data_; }
  const float* data() const { return data_; }
  std::size_t size() const { return count_; }

 private:
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;
  struct Slot {
    ~Slot() { std::free(data); }
    float* data = nullptr;
    std::size_t bytes = 0;
  };
  static thread_local Slot slot_;

  std::size_t count_ = 0;
  std::size_t retain_bytes_ = 0;
  std::size_t bytes_ = 0;  // allocated
  float* data_ = nullptr;
};

thread_local TableBuffer::Slot TableBuffer::slot_;

class EdgeTableOperator final : public AffinityOperator {
 public:
  // Table floats for an n1 x n2 problem (what max_exact_table_entries
  // bounds): one BlockLayout block per G1 edge.
  static std::int64_t TableEntries(int n1, int n2) {
    return static_cast<std::int64_t>(n1) * (n1 - 1) / 2 *
           static_cast<std::int64_t>(BlockLayout(n2).floats);
  }

  EdgeTableOperator(const AffinityModel& model, const F2Params& p)
      : n1_(model.n1()),
        n2_(model.n2()),
        layout_(n2_),
        table_(static_cast<std::size_t>(n1_) * (n1_ - 1) / 2 *
                       layout_.floats +
                   kLanes,  // BlockProduct reads past the last row
               static_cast<std::size_t>(
                   model.options().max_retained_table_bytes)) {
    DiagonalAndRho(model, &diag_, &rho_);
    const EdgeArrays e1 = UnorderedEdges(model.g1());
    // G2's edge attributes in block layout, so that one block is one F2Row.
    const std::size_t m = layout_.floats;
    std::vector<float> d2(m, 1.0f), inv2(m, 1.0f), a2(m, 0.0f), v2(m, 0.0f),
        mask(m, 0.0f);
    const GraphGeometry& g2 = model.g2();
    for (int i2 = 0; i2 + 1 < n2_; ++i2) {
      for (int c = std::max(layout_.start[i2], i2 + 1); c < n2_; ++c) {
        const std::size_t q = layout_.offset[i2] + (c - layout_.start[i2]);
        d2[q] = static_cast<float>(g2.D(i2, c));
        inv2[q] = 1.0f / std::max(d2[q], FLT_MIN);
        a2[q] = static_cast<float>(g2.A(i2, c));
        v2[q] = g2.V(i2, c) ? 1.0f : 0.0f;
        mask[q] = 1.0f;
      }
    }
    for (std::size_t r = 0; r < e1.d.size(); ++r) {
      F2Row(e1.d[r], e1.inv_d[r], e1.angle[r], e1.vis[r], d2.data(),
            inv2.data(), a2.data(), v2.data(), mask.data(), m, p,
            table_.data() + r * m);
    }
    std::fill(table_.data() + e1.d.size() * m,
              table_.data() + table_.size(), 0.0f);
    // For MultiplyAssignment: G2's edges to each node c (row c = the edges
    // {i2, c}, attributes taken in the i2 < c order the table used, masked
    // at i2 = c), and G1's edges.
    const std::size_t nn = static_cast<std::size_t>(n2_) * n2_;
    col_d_.assign(nn, 1.0f), col_inv_.assign(nn, 1.0f);
    col_a_.assign(nn, 0.0f), col_v_.assign(nn, 0.0f), col_mask_.assign(nn, 0.0f);
    for (int c = 0; c < n2_; ++c) {
      for (int i2 = 0; i2 < n2_; ++i2) {
        if (i2 == c) continue;
        const int lo = std::min(i2, c), hi = std::max(i2, c);
        const std::size_t q = static_cast<std::size_t>(c) * n2_ + i2;
        col_d_[q] = static_cast<float>(g2.D(lo, hi));
        col_inv_[q] = 1.0f / std::max(col_d_[q], FLT_MIN);
        col_a_[q] = static_cast<float>(g2.A(lo, hi));
        col_v_[q] = g2.V(lo, hi) ? 1.0f : 0.0f;
        col_mask_[q] = 1.0f;
      }
    }
    e1_ = e1;
    params_ = p;
    grouped_ = static_cast<std::int64_t>(table_.size() * sizeof(float)) <=
               model.options().grouped_kernel_max_table_bytes;
  }

  void Multiply(const std::vector<double>& x,
                std::vector<double>* y) const override {
    const std::size_t n = diag_.size();
    const std::size_t w = static_cast<std::size_t>(layout_.padded);
    // Scratch is per call: Multiply must stay const and thread-safe. x and
    // the block sums in rows padded to whole vectors.
    TableBuffer xf(n1_ * w), scratch(4 * w);
    std::vector<double> ye(n1_ * w, 0.0);
    std::fill(xf.data(), xf.data() + xf.size(), 0.0f);
    for (int i1 = 0; i1 < n1_; ++i1) {
      for (int i2 = 0; i2 < n2_; ++i2)
        xf.data()[i1 * w + i2] = static_cast<float>(x[Row(i1) + i2]);
    }
    float* ta = scratch.data();
    auto* product = grouped_ ? &BlockProductGroups : &BlockProductRows;
    std::size_t r = 0;
    for (int i1 = 0; i1 < n1_; ++i1) {
      for (int j1 = i1 + 1; j1 < n1_; ++j1, ++r) {
        product(table_.data() + r * layout_.floats, layout_,
                     xf.data() + i1 * w, xf.data() + j1 * w,
                     ye.data() + i1 * w, ye.data() + j1 * w, ta, ta + w,
                     ta + 2 * w, ta + 3 * w);
      }
    }
    y->resize(n);
    for (int i1 = 0; i1 < n1_; ++i1) {
      for (int i2 = 0; i2 < n2_; ++i2) {
        const std::size_t a = Row(i1) + i2;
        (*y)[a] = diag_[a] * x[a] + ye[i1 * w + i2];
      }
    }
    for (const SparseEntry& s : rho_) (*y)[s.a] += s.w * x[s.b];
  }

  // M·b needs one column of each block, O(|E1| · n2) values. Gathering them
  // from the table touches a cache line per value; computing them again
  // from the edge attributes (the same F2Row on the same floats, added in
  // the same order, so the same y) is ~4x cheaper.
  void MultiplyAssignment(const std::vector<int>& col, int n2,
                          std::vector<double>* y) const override {
    y->assign(diag_.size(), 0.0);
    for (int i1 = 0; i1 < n1_; ++i1) {
      if (col[i1] >= 0)
        (*y)[static_cast<std::size_t>(i1) * n2 + col[i1]] =
            diag_[i1 * n2 + col[i1]];
    }
    for (const SparseEntry& s : rho_) {
      const int i1 = static_cast<int>(s.b / n2);
      if (col[i1] == static_cast<int>(s.b % n2)) (*y)[s.a] += s.w;
    }
    std::vector<float> f(static_cast<std::size_t>(n2_));
    for (int i1 = 0; i1 < n1_; ++i1) {
      double* yr = y->data() + Row(i1);
      for (int j1 = 0; j1 < n1_; ++j1) {
        const int c = col[j1];
        if (j1 == i1 || c < 0) continue;
        // b = (j1, c): y[i1, i2] += f2({i1, j1}, {i2, c}), i2 != c.
        const std::size_t e = UnorderedIndex(std::min(i1, j1), std::max(i1, j1));
        const std::size_t q = static_cast<std::size_t>(c) * n2_;
        F2Row(e1_.d[e], e1_.inv_d[e], e1_.angle[e], e1_.vis[e],
              col_d_.data() + q, col_inv_.data() + q, col_a_.data() + q,
              col_v_.data() + q, col_mask_.data() + q,
              static_cast<std::size_t>(n2_), params_, f.data());
        for (int i2 = 0; i2 < n2_; ++i2) yr[i2] += f[i2];
      }
    }
  }

  std::int64_t bytes() const {
    return static_cast<std::int64_t>(table_.size() * sizeof(float) +
                                     diag_.size() * sizeof(double) +
                                     rho_.size() * sizeof(SparseEntry));
  }

 private:
  std::size_t Row(int i1) const { return static_cast<std::size_t>(i1) * n2_; }
  // Index of G1 edge {i, j}, i < j, in UnorderedEdges order.
  std::size_t UnorderedIndex(int i, int j) const {
    return static_cast<std::size_t>(i) * n1_ -
           static_cast<std::size_t>(i) * (i + 1) / 2 +
           static_cast<std::size_t>(j - i - 1);
  }

  int n1_, n2_;
  BlockLayout layout_;
  TableBuffer table_;  // |E1| blocks of layout_.floats
  EdgeArrays e1_;
  std::vector<float> col_d_, col_inv_, col_a_, col_v_, col_mask_;  // n2 x n2
  F2Params params_{};
  bool grouped_ = true;  // BlockProductGroups, else BlockProductRows
  std::vector<double> diag_;
  std::vector<SparseEntry> rho_;
};

// f2 at histogram-bin centres, for the approximate M·1 that ranks candidates.
class BinKernel {
 public:
  explicit BinKernel(const MatchingOptions& o) : o_(o.pruning) {
    const int b = o_.angle_bins * o_.log_distance_bins;
    log_lo_ = std::log(o_.min_distance);
    log_step_ = (std::log(o_.max_distance) - log_lo_) / o_.log_distance_bins;
    kernel_.resize(b, b);
    for (int p = 0; p < b; ++p) {
      for (int q = 0; q < b; ++q) {
        kernel_(p, q) =
            EdgeAffinity(CentreD(p), CentreA(p), true, CentreD(q), CentreA(q),
                         true, o.sigma_d, o.sigma_alpha);
      }
    }
  }

  int bins_per_visibility() const { return static_cast<int>(kernel_.rows()); }
  const Eigen::MatrixXd& kernel() const { return kernel_; }

  int Bin(double d, double angle) const {
    const int ab =
        std::clamp(static_cast<int>(angle / std::numbers::pi * o_.angle_bins),
                   0, o_.angle_bins - 1);
    const double ld = std::log(std::max(d, o_.min_distance));
    const int db = std::clamp(static_cast<int>((ld - log_lo_) / log_step_), 0,
                              o_.log_distance_bins - 1);
    return ab * o_.log_distance_bins + db;
  }

 private:
  double CentreA(int bin) const {
    return (bin / o_.log_distance_bins + 0.5) * std::numbers::pi /
           o_.angle_bins;
  }
  double CentreD(int bin) const {
    return std::exp(log_lo_ + (bin % o_.log_distance_bins + 0.5) * log_step_);
  }

  PruningOptions o_;
  double log_lo_ = 0, log_step_ = 1;
  Eigen::MatrixXd kernel_;  // one visibility class (f2 is 0 across classes)
};

// Per node, histograms of its edges' bins, one block per visibility value.
Eigen::MatrixXd EdgeHistograms(const GraphGeometry& g, const BinKernel& k,
                               bool visible) {
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(g.n, k.bins_per_visibility());
  for (int i = 0; i < g.n; ++i) {
    for (int j = 0; j < g.n; ++j) {
      if (i != j && g.V(i, j) == visible)
        h(i, k.Bin(g.D(i, j), g.A(i, j))) += 1;
    }
  }
  return h;
}

// Candidate assignments. The proxy is the approximate degree (M·1)_a =
// f1 + Σ_bins h1ᵀ K h2, divided by the geometric mean of its row and column
// means so that "hub" nodes with many strong edges do not become everybody's
// favourite (one Sinkhorn-like step). Kept: each node's top-k partners on
// either side, plus the one-to-one assignment that maximizes the proxy (so a
// full matching always exists among the candidates).
std::vector<char> SelectCandidates(const AffinityModel& model,
                                   const BinKernel& kernel, int k) {
  const int n1 = model.n1(), n2 = model.n2();
  Eigen::MatrixXd deg(n1, n2);
  for (int i1 = 0; i1 < n1; ++i1) {
    for (int i2 = 0; i2 < n2; ++i2) deg(i1, i2) = model.Entry(i1, i2, i1, i2);
  }
  for (bool vis : {false, true}) {
    const Eigen::MatrixXd h1 = EdgeHistograms(model.g1(), kernel, vis);
    const Eigen::MatrixXd h2 = EdgeHistograms(model.g2(), kernel, vis);
    deg.noalias() += (h1 * kernel.kernel()) * h2.transpose();
  }
  const Eigen::VectorXd row = deg.rowwise().mean();
  const Eigen::VectorXd col = deg.colwise().mean();
  for (int i1 = 0; i1 < n1; ++i1) {
    for (int i2 = 0; i2 < n2; ++i2) {
      const double norm = std::sqrt(row(i1) * col(i2));
      deg(i1, i2) = norm > 0 ? deg(i1, i2) / norm : 0.0;
    }
  }
  std::vector<char> keep(static_cast<std::size_t>(n1) * n2, 0);
  std::vector<int> idx;
  auto top = [&](int count, auto score, auto mark) {
    idx.resize(count);
    for (int t = 0; t < count; ++t) idx[t] = t;
    const int kk = std::min(k, count);
    std::partial_sort(idx.begin(), idx.begin() + kk, idx.end(),
                      [&](int a, int b) {
                        const double sa = score(a), sb = score(b);
                        return sa != sb ? sa > sb : a < b;
                      });
    for (int t = 0; t < kk; ++t) mark(idx[t]);
  };
  for (int i1 = 0; i1 < n1; ++i1) {
    top(
        n2, [&](int i2) { return deg(i1, i2); },
        [&](int i2) { keep[static_cast<std::size_t>(i1) * n2 + i2] = 1; });
  }
  for (int i2 = 0; i2 < n2; ++i2) {
    top(
        n1, [&](int i1) { return deg(i1, i2); },
        [&](int i1) { keep[static_cast<std::size_t>(i1) * n2 + i2] = 1; });
  }
  // Row-major copy for the assignment solver (Eigen is column-major).
  std::vector<double> w(static_cast<std::size_t>(n1) * n2);
  for (int i1 = 0; i1 < n1; ++i1) {
    for (int i2 = 0; i2 < n2; ++i2)
      w[static_cast<std::size_t>(i1) * n2 + i2] = deg(i1, i2);
  }
  LinearAssignmentSolver lap;
  const std::vector<int>& best = lap.SolveMax(w.data(), n1, n2);
  for (int i1 = 0; i1 < n1; ++i1)
    keep[static_cast<std::size_t>(i1) * n2 + best[i1]] = 1;
  return keep;
}

// out[q] = f2(edge q of the first arrays, edge q of the second), q < count.
ROOMCAT_SIMD_CLONES
void F2Pairs(const float* __restrict d1, const float* __restrict inv1,
             const float* __restrict a1, const float* __restrict v1,
             const float* __restrict d2, const float* __restrict inv2,
             const float* __restrict a2, const float* __restrict v2,
             std::size_t count, F2Params p, float* __restrict out) {
  for (std::size_t q = 0; q < count; ++q) {
    const float rel = (d1[q] - d2[q]) * std::min(inv1[q], inv2[q]);
    const float da = a1[q] - a2[q];
    const float same = 1.0f - std::abs(v1[q] - v2[q]);
    out[q] = same * 0.5f *
             (FastExpNonPositive(rel * rel * p.neg_half_inv_sd2) +
              FastExpNonPositive(da * da * p.neg_half_inv_sa2));
  }
}

// n x n edge attributes of one graph in float, for gathers.
struct FloatGeometry {
  explicit FloatGeometry(const GraphGeometry& g)
      : n(g.n),
        d(g.distance.size()),
        inv_d(d.size()),
        angle(d.size()),
        vis(d.size()) {
    for (std::size_t k = 0; k < d.size(); ++k) {
      d[k] = static_cast<float>(g.distance[k]);
      inv_d[k] = 1.0f / std::max(d[k], FLT_MIN);
      angle[k] = static_cast<float>(g.angle[k]);
      vis[k] = g.visible[k] ? 1.0f : 0.0f;
    }
  }
  // out[q] = attribute(i, nodes[q]).
  void GatherRow(int i, const std::vector<int>& nodes, std::vector<float>* od,
                 std::vector<float>* oinv, std::vector<float>* oa,
                 std::vector<float>* ov) const {
    const std::size_t base = static_cast<std::size_t>(i) * n;
    for (std::size_t q = 0; q < nodes.size(); ++q) {
      const std::size_t k = base + static_cast<std::size_t>(nodes[q]);
      (*od)[q] = d[k];
      (*oinv)[q] = inv_d[k];
      (*oa)[q] = angle[k];
      (*ov)[q] = vis[k];
    }
  }
  int n;
  std::vector<float> d, inv_d, angle, vis;
};

// M restricted to the candidate assignments, dense symmetric float.
class CandidateOperator final : public AffinityOperator {
 public:
  CandidateOperator(const AffinityModel& model, std::vector<char> active,
                    const F2Params& p)
      : active_(std::move(active)) {
    const int n2 = model.n2();
    for (std::int64_t a = 0; a < model.num_assignments(); ++a) {
      if (active_[a]) list_.push_back(a);
    }
    const std::size_t m = list_.size();
    std::vector<int> r1(m), r2(m);
    for (std::size_t q = 0; q < m; ++q) {
      r1[q] = static_cast<int>(list_[q] / n2);
      r2[q] = static_cast<int>(list_[q] % n2);
    }
    matrix_.resize(m * m);
    const FloatGeometry f1(model.g1()), f2(model.g2());
    std::vector<float> d1(m), inv1(m), a1(m), v1(m), d2(m), inv2(m), a2(m),
        v2(m);
    for (std::size_t row = 0; row < m; ++row) {
      f1.GatherRow(r1[row], r1, &d1, &inv1, &a1, &v1);
      f2.GatherRow(r2[row], r2, &d2, &inv2, &a2, &v2);
      float* out = matrix_.data() + row * m;
      F2Pairs(d1.data(), inv1.data(), a1.data(), v1.data(), d2.data(),
              inv2.data(), a2.data(), v2.data(), m, p, out);
      // Same node on one side: f1 on the diagonal, ρ or 0 otherwise (eq. 3).
      for (std::size_t q = 0; q < m; ++q) {
        if (r1[q] == r1[row] || r2[q] == r2[row]) {
          out[q] =
              static_cast<float>(model.Entry(r1[row], r2[row], r1[q], r2[q]));
        }
      }
    }
  }

  void Multiply(const std::vector<double>& x,
                std::vector<double>* y) const override {
    const std::size_t m = list_.size();
    // Scratch is per call: Multiply must stay const and thread-safe.
    std::vector<double> xq(m), yq(m);
    for (std::size_t q = 0; q < m; ++q) xq[q] = x[list_[q]];
    DenseProduct(matrix_.data(), m, xq.data(), yq.data());
    y->assign(x.size(), 0.0);
    for (std::size_t q = 0; q < m; ++q) (*y)[list_[q]] = yq[q];
  }

  bool Active(std::int64_t a) const override { return active_[a] != 0; }

  std::int64_t num_candidates() const {
    return static_cast<std::int64_t>(list_.size());
  }
  std::int64_t bytes() const {
    return static_cast<std::int64_t>(matrix_.size() * sizeof(float) +
                                     list_.size() * sizeof(std::int64_t) +
                                     active_.size());
  }

 private:
  std::vector<char> active_;
  std::vector<std::int64_t> list_;
  std::vector<float> matrix_;  // list_.size()², symmetric
};

class FastMatcher final : public GraphMatcher {
 public:
  explicit FastMatcher(const MatchingOptions& o)
      : GraphMatcher(o), params_(MakeF2Params(o)), kernel_(o) {}
  std::string_view name() const override { return "fast"; }

 protected:
  Result<MatchResult> MatchOrdered(const AffinityModel& model) const override {
    const PruningOptions& po = options().pruning;
    const std::int64_t entries =
        EdgeTableOperator::TableEntries(model.n1(), model.n2());
    const bool too_big = entries > po.max_exact_table_entries;
    const bool prune = po.mode == PruningMode::kOn ||
                       (po.mode == PruningMode::kAuto && too_big);
    if (po.mode == PruningMode::kOff && too_big) {
      return ResourceExhaustedError(
          "fast matcher: exact edge-pair table for " +
          std::to_string(model.n1()) + " x " + std::to_string(model.n2()) +
          " nodes has " + std::to_string(entries) +
          " entries, above matching.pruning.max_exact_table_entries = " +
          std::to_string(po.max_exact_table_entries) + " (pruning is off)");
    }
    MatchResult r;
    SolveStats stats;
    if (prune) {
      const CandidateOperator op(
          model, SelectCandidates(model, kernel_, po.candidates_per_node),
          params_);
      r.assignment = SolveMatching(model, op, &stats);
      r.candidate_assignments = op.num_candidates();
      r.affinity_bytes = op.bytes();
      r.pruned = true;
    } else {
      const EdgeTableOperator op(model, params_);
      r.assignment = SolveMatching(model, op, &stats);
      r.candidate_assignments = model.num_assignments();
      r.affinity_bytes = op.bytes();
    }
    r.power_iterations = stats.power_iterations;
    r.ipfp_iterations = stats.ipfp_iterations;
    return r;
  }

 private:
  F2Params params_;
  BinKernel kernel_;
};

}  // namespace

Result<std::unique_ptr<GraphMatcher>> MakeFastMatcher(
    const MatchingOptions& options) {
  RC_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<GraphMatcher>(new FastMatcher(options));
}

}  // namespace roomcat::matching
