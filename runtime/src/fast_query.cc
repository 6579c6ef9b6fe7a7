// The kernels of fast_query.h and their selection. Compiled for the
// baseline ISA; only the kernels and the open-time mask checks carry
// target attributes, and SelectFastQuery hands them out only on a CPU that
// runs them (checked once, __builtin_cpu_supports).
#include "runtime/src/fast_query.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define CTAB_FAST_QUERY_X86 1
#include <immintrin.h>
#endif

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "ctab/ctab.h"
#include "runtime/src/fast_query_ops.h"
#include "runtime/src/pair_bitmap.h"
#include "runtime/src/pair_directory.h"
#include "runtime/src/pair_lookup.h"

namespace ctab::rt {

#if defined(CTAB_FAST_QUERY_X86)

FastIsa BestFastIsa() {
  static const FastIsa best = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi2")
                                  ? FastIsa::kAvx2
                                  : FastIsa::kNone;
  return best;
}

bool CpuRunsFastQuery() { return BestFastIsa() != FastIsa::kNone; }

namespace {

// CTAB_E_INVALID if any of the n coordinates is NaN or inf (takes
// precedence), else CTAB_E_OUTSIDE; *pairs = 0. Out of line: the kernels'
// one rare branch.
[[gnu::noinline, gnu::cold]] int BadQueryN(const double* tcp, int n, uint64_t* pairs) noexcept {
  if (pairs != nullptr) *pairs = 0;
  if (tcp == nullptr) return CTAB_E_INVALID;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(tcp[i])) return CTAB_E_INVALID;
  }
  return CTAB_E_OUTSIDE;
}
inline int BadQuery(const double* tcp, uint64_t* pairs) noexcept {
  return BadQueryN(tcp, 6, pairs);
}

// A pair with a resolved bitmap (6D, 5D, 4D): one load.
CTAB_FAST_TARGET int QueryBitmap(const void* ctx, const double* tcp, uint64_t* pairs) noexcept {
  const FastPair& f = *static_cast<const FastPair*>(ctx);
  uint64_t q[3];
  if (tcp == nullptr || !MapCells(f, tcp, q)) [[unlikely]]
    return BadQuery(tcp, pairs);
  const uint64_t i = FoldedIndex(f, q);
  const int hit = static_cast<int>(BitmapBit(f.bitmap, i));  // CTAB_COLLISION is 1
  if (pairs != nullptr) *pairs = static_cast<uint64_t>(hit);
  return hit;
}

// A bitmap pair with its block summary: the block's state (one load from
// the small summary), the bitmap only for a mixed block.
CTAB_FAST_TARGET int QueryBitmapSummary(const void* ctx, const double* tcp,
                                        uint64_t* pairs) noexcept {
  const FastPair& f = *static_cast<const FastPair*>(ctx);
  uint64_t q[3];
  if (tcp == nullptr || !MapCells(f, tcp, q)) [[unlikely]]
    return BadQuery(tcp, pairs);
  const uint64_t i = FoldedIndex(f, q);
  uint32_t s = SummaryState(f.summary, i >> f.summary_shift);
  if (s == kSummaryMixed) s = static_cast<uint32_t>(BitmapBit(f.bitmap, i));
  if (pairs != nullptr) *pairs = s;
  return static_cast<int>(s);  // CTAB_COLLISION is kSummaryCollides is 1
}

// The batch of a bitmap table: the kernel's mapping and index for a block
// of queries, each bitmap word prefetched, then the bits read, so the
// misses of independent queries overlap (Table::QueryBatch's pipeline with
// the kernel's instructions).
CTAB_FAST_TARGET int BatchBitmapImpl(const FastPair& f, size_t n, const double* tcp, int* results,
                                     uint64_t* pairs) noexcept {
  constexpr size_t kBlock = kBatchBlock;
  uint64_t bit[kBlock];
  bool ok[kBlock];
  for (size_t b = 0; b < n; b += kBlock) {
    const size_t m = n - b < kBlock ? n - b : kBlock;
    for (size_t j = 0; j < m; ++j) {
      uint64_t q[3];
      ok[j] = MapCells(f, tcp + (b + j) * 6, q);
      const uint64_t i = FoldedIndex(f, q);
      bit[j] = ok[j] ? i : 0;  // a bad query's cells are clamped anyway; 0 is surely valid
      __builtin_prefetch(f.bitmap + (bit[j] >> 6));
    }
    for (size_t j = 0; j < m; ++j) {
      const int r = ok[j] ? static_cast<int>(BitmapBit(f.bitmap, bit[j]))
                          : BadQuery(tcp + (b + j) * 6, nullptr);
      results[b + j] = r;
      if (pairs != nullptr) pairs[b + j] = r == CTAB_COLLISION ? 1 : 0;
    }
  }
  return 0;
}

// A 4D search entry (boundary block of a partial directory): the plain
// path's search on the folded cell. Out of line: never taken on the
// shipped tables (one entry per key).
[[gnu::noinline]] bool Search4D(const FastPair& f, uint64_t code, const uint64_t* q,
                                uint32_t entry) noexcept {
  uint32_t c[6];
  std::memcpy(c, q, sizeof c);
  FoldCell(*f.pair, c);
  return SearchCollides(*f.pair, code, c, entry);
}

// 4D pair: the directory entry of the key code, then the slice's row field.
CTAB_FAST_TARGET int QueryDirectory4D(const void* ctx, const double* tcp,
                                      uint64_t* pairs) noexcept {
  const FastPair& f = *static_cast<const FastPair*>(ctx);
  uint64_t q[3];
  __m128i split;
  if (tcp == nullptr || !MapCells(f, tcp, q, &split)) [[unlikely]]
    return BadQuery(tcp, pairs);
  const uint64_t flip = FlipMask(f, q);
  const uint64_t code = DepositedIndex(f, q) ^ (f.fold_xor & flip);
  const uint32_t e = f.dir[code >> f.dir_shift];
  bool hit;
  if (e & kDirSearch) [[unlikely]] {
    hit = Search4D(f, code, q, e);
  } else {
    const uint64_t rc = static_cast<uint64_t>(_mm_cvtsi128_si64(split));
    const uint32_t r = static_cast<uint32_t>(rc) ^ (f.flip0 & static_cast<uint32_t>(flip));
    const uint32_t col = static_cast<uint32_t>(rc >> 32) ^ (f.flip1 & static_cast<uint32_t>(flip));
    hit = ((e & kDirHit) != 0) & PayloadHoldsAt(*f.pair, e & kDirPayloadMask, r, col);
  }
  if (pairs != nullptr) *pairs = hit;
  return hit ? CTAB_COLLISION : CTAB_FREE;
}

[[gnu::target("bmi2")]] uint64_t Pdep(uint64_t x, uint64_t m) { return _pdep_u64(x, m); }

// The index term of axis j for its (folded) cell v: what the portable path
// adds for it. Directory (4D): the spread table, split axes nothing.
// Bitmap (BitmapIndexAs): key axes the spread table times m (6D: m = 1);
// 5D split axis itself; 4D row axis times cols, column axis itself.
uint64_t PortableTerm(const PairView& p, bool bitmap, int j, uint32_t v) {
  const bool split = j == p.split0 || j == p.split1;
  if (!bitmap) return split ? 0 : p.spread[j][v];  // 4D directory: the key code
  if (p.dims == 6) return p.spread[j][v];
  if (!split) return p.spread[j][v] * p.bitmap_cells_per_key;
  // BitmapIndexAs: 5D + c[split0]; 4D + c[split0] * cols + c[split1].
  return p.dims == 4 && j == p.split0 ? uint64_t{v} * p.slice_cols : v;
}

// Derives f's masks from p's spread tables and checks them cell value by
// cell value, folded values included (fast_query.h). False if any differs.
bool DeriveMasks(const PairView& p, bool bitmap, FastPair* f) {
  const uint32_t grid_y = p.grid_y;
  if (p.folded) {
    // The bit test of the fold needs grid_y = 2^b and axis_cells[1] = 2^(b-1).
    if (grid_y < 2 || (grid_y & (grid_y - 1)) != 0 || p.axis_cells[1] * 2 != grid_y) return false;
    f->fold_shift = static_cast<uint32_t>(Log2Exact(grid_y) - 1);
  } else {
    f->fold_shift = 31;
  }
  uint64_t all = 0;
  for (int j = 0; j < 6; ++j) {
    const uint32_t n = p.axis_cells[j];
    if (n == 0 || n > (uint32_t{1} << kMaxAxisBits) || (n & (n - 1)) != 0) return false;
    // The all-ones cell's term has every bit of the axis (power-of-two count).
    const uint64_t m = PortableTerm(p, bitmap, j, n - 1);
    if (std::popcount(m) > kMaxAxisBits || (m & all) != 0) return false;  // disjoint
    all |= m;
    f->mask[j] = m;
    for (uint32_t c = 0; c < n; ++c) {
      if (Pdep(c, m) != PortableTerm(p, bitmap, j, c)) return false;
    }
  }
  f->fold_xor = 0;
  if (p.folded) {
    const uint32_t top = grid_y - 1;
    f->fold_xor = f->mask[1] | f->mask[4];
    // Every unfolded value of the reflected axes, through the bit test and
    // the xor, against FoldCell's compare and subtraction.
    for (uint32_t c = 0; c < grid_y; ++c) {
      const bool flip = ((c >> f->fold_shift) & 1) != 0;
      if (flip != (c >= p.axis_cells[1])) return false;
      if (flip && (Pdep(c, f->mask[1]) ^ f->mask[1]) != PortableTerm(p, bitmap, 1, top - c))
        return false;
      if ((Pdep(c, f->mask[4]) ^ f->mask[4]) != PortableTerm(p, bitmap, 4, top - c)) return false;
      if ((c ^ top) != top - c) return false;  // the 4D row / column reflection
    }
  }
  return true;
}

}  // namespace

namespace {

// The multi-pair kernel: FastMulti's mapping, then each pair's index and
// bit (fast_query.h), every robot's cells left in `cells`. In three
// rounds over the pairs so that their misses overlap: every index and
// summary state (the summaries stay in L1/L2), a prefetch of each pair's
// bitmap word (branch-free: a pair whose block is not mixed prefetches its
// summary word again, already in cache), then the bits. One round per pair
// with the summary branch in it let a mispredicted branch discard the
// other pairs' loads in flight.
CTAB_FAST_TARGET inline int MultiLookup(const FastMulti& m, const double* tcp, uint64_t* pairs,
                                        uint32_t* cells) noexcept {
  if (tcp == nullptr) [[unlikely]]
    return BadQueryN(tcp, m.axes, pairs);
  int ok = 0;
  for (int g = 0; g < 4 * kFastMultiMaxRobots; g += 4) {
    if (g >= m.axes) break;
    // Lanes g.. g+3 that hold query coordinates (the rest load 0.0).
    const __m256i lane = _mm256_setr_epi64x(g, g + 1, g + 2, g + 3);
    const __m256i load = _mm256_cmpgt_epi64(_mm256_set1_epi64x(m.axes), lane);
    int in;
    const __m128i c = MapFour(_mm256_maskload_pd(tcp + g, load), m.min + g, m.max + g,
                              m.scale + g, m.last + g, &in);
    ok |= in << g;
    _mm_store_si128(reinterpret_cast<__m128i*>(cells + g), c);
  }
  if (ok != (1 << ((m.axes + 3) / 4 * 4)) - 1) [[unlikely]]
    return BadQueryN(tcp, m.axes, pairs);
  uint64_t index[kFastMultiMaxPairs];
  uint32_t state[kFastMultiMaxPairs];
  const int n = m.pairs;
  for (int k = 0; k < n; ++k) {
    const FastMulti::Pair& pr = m.pair[k];
    const uint32_t* ca = cells + 3 * pr.a;
    const uint32_t* cb = cells + 3 * pr.b;
    const uint64_t i = DepositSix(pr.mask, ca[0], ca[1], ca[2], cb[0], cb[1], cb[2]) ^
                       (pr.fold_xor & FlipOf(pr.fold_shift, ca[1]));
    index[k] = i;
    // The table decides whether the pairs have summaries: predictable.
    state[k] = pr.summary != nullptr ? SummaryState(pr.summary, i >> pr.summary_shift)
                                     : kSummaryMixed;
  }
  for (int k = 0; k < n; ++k) {
    const FastMulti::Pair& pr = m.pair[k];
    const uint64_t* word = pr.bitmap + (index[k] >> 6);
    const uint64_t* own =
        pr.summary != nullptr ? pr.summary + ((index[k] >> pr.summary_shift) >> 5) : word;
    __builtin_prefetch(state[k] == kSummaryMixed ? word : own);
  }
  uint64_t hits = 0;
  for (int k = 0; k < n; ++k) {
    uint32_t s = state[k];
    if (s == kSummaryMixed) s = static_cast<uint32_t>(BitmapBit(m.pair[k].bitmap, index[k]));
    hits |= uint64_t{s} << k;
  }
  if (pairs != nullptr) *pairs = hits;
  return hits != 0 ? CTAB_COLLISION : CTAB_FREE;
}

CTAB_FAST_TARGET int QueryMultiBitmap(const void* ctx, const double* tcp,
                                      uint64_t* pairs) noexcept {
  alignas(16) uint32_t cells[4 * kFastMultiMaxRobots];
  return MultiLookup(*static_cast<const FastPair*>(ctx)->multi, tcp, pairs, cells);
}

// Fills *m for v (3..kFastMultiMaxRobots robots, 1..kFastMultiMaxPairs
// pairs, each with a bitmap whose masks check out), false otherwise; the
// pairs' summaries as `summary` says (fast_query.h).
bool FillMulti(const TableView& v, FastSummary summary, FastMulti* m) {
  const size_t robots = v.robots.size();
  if (robots < 3 || robots > static_cast<size_t>(kFastMultiMaxRobots)) return false;
  if (v.pairs.empty() || v.pairs.size() > static_cast<size_t>(kFastMultiMaxPairs)) return false;
  if (v.axes.size() != 3 * robots) return false;
  *m = FastMulti{};
  m->axes = static_cast<int>(3 * robots);
  for (int i = 0; i < m->axes; ++i) {
    m->min[i] = v.axes[i].min;
    m->max[i] = v.axes[i].max;
    m->scale[i] = v.axes[i].scale;
    m->last[i] = v.axes[i].cells - 1;
  }
  m->pairs = static_cast<int>(v.pairs.size());
  uint64_t bitmap_bytes = 0;
  for (const PairView& p : v.pairs) bitmap_bytes += p.bitmap.size() * 8;
  const bool use_summary = summary == FastSummary::kOn || (summary == FastSummary::kAuto &&
                                                           bitmap_bytes >= kSummaryMinBitmapBytes);
  for (size_t k = 0; k < v.pairs.size(); ++k) {
    const PairView& p = v.pairs[k];
    if (p.n == 0 || p.bitmap.empty() || p.robot_a >= robots || p.robot_b >= robots) return false;
    for (int i = 0; i < 6; ++i) {
      const uint32_t r = i < 3 ? p.robot_a : p.robot_b;
      // The unfolded cell count of each axis must be the pair's (verified at open).
      if (v.axes[3 * r + i % 3].cells != (i % 3 == 1 ? p.grid_y : p.axis_cells[i])) return false;
    }
    FastPair one;
    if (!DeriveMasks(p, /*bitmap=*/true, &one)) return false;
    uint64_t all = 0;
    for (uint64_t mk : one.mask) all |= mk;
    if ((all >> 6) >= p.bitmap.size()) return false;  // the largest index is all the bits
    FastMulti::Pair& pr = m->pair[k];
    std::memcpy(pr.mask, one.mask, sizeof pr.mask);
    pr.fold_xor = one.fold_xor;
    pr.fold_shift = one.fold_shift;
    pr.a = p.robot_a;
    pr.b = p.robot_b;
    pr.bitmap = p.bitmap.data();
    if (use_summary && !p.summary.empty()) {
      pr.summary = p.summary.data();
      pr.summary_shift = static_cast<uint32_t>(p.summary_shift);
    }
  }
  return true;
}

}  // namespace

QueryFn SelectFastQuery(const TableView& v, FastPair* f, FastIsa isa, FastSummary summary,
                        FastMulti* multi) {
  if (isa == FastIsa::kBest) isa = BestFastIsa();
  if (isa == FastIsa::kNone || static_cast<int>(isa) > static_cast<int>(BestFastIsa())) {
    return nullptr;  // none asked, or more than this CPU runs
  }
  if (v.robots.size() != 2) {
    if (multi == nullptr || !FillMulti(v, summary, multi)) return nullptr;
    *f = FastPair{};
    f->multi = multi;
    return &QueryMultiBitmap;
  }
  if (v.pairs.size() != 1 || v.axes.size() != 6) return nullptr;
  const PairView& p = v.pairs[0];
  if (p.robot_a != 0 || p.robot_b != 1 || p.n == 0) return nullptr;
  *f = FastPair{};
  for (int i = 0; i < 6; ++i) {
    f->min[i] = v.axes[i].min;
    f->max[i] = v.axes[i].max;
    f->scale[i] = v.axes[i].scale;
    f->last[i] = v.axes[i].cells - 1;
    // The cell of the unfolded axis must be the pair's (verified at open).
    if (v.axes[i].cells != (i % 3 == 1 ? p.grid_y : p.axis_cells[i])) return nullptr;
  }
  f->pair = &p;
  if (!p.bitmap.empty()) {
    if (!DeriveMasks(p, /*bitmap=*/true, f)) return nullptr;
    uint64_t all = 0;
    for (uint64_t m : f->mask) all |= m;
    if ((all >> 6) >= p.bitmap.size()) return nullptr;  // the largest index is all the bits
    f->bitmap = p.bitmap.data();
    const bool use_summary =
        summary == FastSummary::kOn ||
        (summary == FastSummary::kAuto && p.bitmap.size() * 8 > kSummaryMinBitmapBytes);
    if (use_summary && !p.summary.empty()) {
      // The summary covers every word (BuildBitmapSummary): block count
      // = ceil(words / words per block) <= 32 * summary words.
      const uint64_t block_words = uint64_t{1} << (p.summary_shift - 6);
      if ((p.bitmap.size() + block_words - 1) / block_words > p.summary.size() * 32) return nullptr;
      f->summary = p.summary.data();
      f->summary_shift = static_cast<uint32_t>(p.summary_shift);
      return &QueryBitmapSummary;
    }
    return &QueryBitmap;
  }
  if (p.dims != 4 || p.dir.empty()) return nullptr;
  if (!DeriveMasks(p, /*bitmap=*/false, f)) return nullptr;
  uint64_t all = 0;
  for (uint64_t m : f->mask) all |= m;
  if ((all >> p.dir_shift) >= p.dir.size()) return nullptr;
  f->dir = p.dir.data();
  f->dir_shift = p.dir_shift;
  f->split[0] = static_cast<uint32_t>(p.split0);
  f->split[1] = static_cast<uint32_t>(p.split1);
  const uint32_t top = p.grid_y - 1;
  auto reflected = [&](int j) { return p.folded && (j == 1 || j == 4) ? top : 0u; };
  f->flip0 = reflected(p.split0);
  f->flip1 = reflected(p.split1);
  return &QueryDirectory4D;
}

int FastBatchBitmap(const FastPair& f, size_t n, const double* tcp, int* results,
                    uint64_t* pairs) noexcept {
  return BatchBitmapImpl(f, n, tcp, results, pairs);
}

bool IsFastMulti(QueryFn fn) { return fn == &QueryMultiBitmap; }

int FastMultiNotFree(const FastPair& f, const double* tcp, uint64_t* pairs,
                     uint32_t* cells) noexcept {
  alignas(16) uint32_t all[4 * kFastMultiMaxRobots];
  const int rc = MultiLookup(*f.multi, tcp, pairs, all);
  std::memcpy(cells, all, static_cast<size_t>(f.multi->axes) * sizeof(uint32_t));
  return rc;
}

#else  // no x86-64 kernels: every table keeps the portable path

FastIsa BestFastIsa() { return FastIsa::kNone; }
bool CpuRunsFastQuery() { return false; }
QueryFn SelectFastQuery(const TableView&, FastPair*, FastIsa, FastSummary, FastMulti*) {
  return nullptr;
}
int FastBatchBitmap(const FastPair&, size_t, const double*, int*, uint64_t*) noexcept {
  return CTAB_E_INVALID;  // never called: no kernel is ever selected
}
bool IsFastMulti(QueryFn) { return false; }
int FastMultiNotFree(const FastPair&, const double*, uint64_t*, uint32_t*) noexcept {
  return CTAB_E_INVALID;  // never called: no kernel is ever selected
}

#endif

}  // namespace ctab::rt
