#include "runtime/src/table.h"

#include <algorithm>
#include <bit>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <new>

#include "ctab/ctab.h"
#include "runtime/src/exact_fallback.h"
#include "runtime/src/motion_advance.h"
#include "runtime/src/pair_bitmap.h"
#include "runtime/src/pair_lookup.h"

namespace ctab::rt {

int Table::OpenFile(const std::string& path, std::unique_ptr<Table>* out, std::string* detail) {
  std::unique_ptr<Table> t(new (std::nothrow) Table());
  if (t == nullptr) return CTAB_E_NOMEM;
  int rc = t->bytes_.OpenFile(path, detail);
  if (rc == 0) rc = t->Init(detail, kBitmapBudgetBytes);
  if (rc != 0) {
    if (rc != CTAB_E_IO && rc != CTAB_E_NOMEM) *detail = path + ": " + *detail;
    return rc;
  }
  *out = std::move(t);
  return 0;
}

int Table::OpenMemory(const void* data, size_t size, std::unique_ptr<Table>* out,
                      std::string* detail) {
  return OpenMemoryWithBitmapBudget(data, size, kBitmapBudgetBytes, out, detail);
}

int Table::OpenMemoryWithBitmapBudget(const void* data, size_t size, uint64_t bitmap_budget_bytes,
                                      std::unique_ptr<Table>* out, std::string* detail) {
  std::unique_ptr<Table> t(new (std::nothrow) Table());
  if (t == nullptr) return CTAB_E_NOMEM;
  int rc = t->bytes_.CopyFrom(data, size, detail);
  if (rc == 0) rc = t->Init(detail, bitmap_budget_bytes);
  if (rc != 0) return rc;
  *out = std::move(t);
  return 0;
}

Table::~Table() = default;

int Table::Init(std::string* detail, uint64_t bitmap_budget_bytes) {
  const int rc = ParseTable(bytes_.data(), bytes_.size(), &view_, detail, bitmap_budget_bytes);
  two_robots_ = rc == 0 && view_.robots.size() == 2 && view_.pairs.size() == 1;
  if (rc == 0) {
    const QueryFn fn =
        SelectFastQuery(view_, &fast_, FastIsa::kBest, FastSummary::kAuto, &multi_);
    if (fn != nullptr) query_fn_ = inner_fn_ = fn;
    const bool multi_kernel = fn != nullptr && IsFastMulti(fn);
    // Motion walk coarse maps; a pair without one (memory short) is walked
    // cell by cell, with the same answers.
    coarse_.resize(view_.pairs.size());
    for (size_t k = 0; k < view_.pairs.size(); ++k) BuildCoarseMap(view_.pairs[k], &coarse_[k]);
    if (view_.three_valued) {
      exact_ = ExactFallback::Create(view_);
      if (exact_ != nullptr) advance_ = MotionAdvance::Create(exact_->checker());
      if (exact_ == nullptr || advance_ == nullptr) {
        *detail = "out of memory while setting up the exact model";
        return CTAB_E_NOMEM;
      }
      query_fn_ = multi_kernel ? &ThreeValuedMultiThunk : &ThreeValuedThunk;
    }
  }
  fast_.owner = this;
  return rc;
}

void Table::SetMotionSpeedScaleForTesting(double scale, bool end_checks) {
  if (advance_ != nullptr) advance_->SetSpeedScaleForTesting(scale, end_checks);
}

void Table::UsePortableQueryForTesting() {
  inner_fn_ = &PortableNotFreeThunk;
  query_fn_ = view_.three_valued ? &ThreeValuedThunk : &PortableThunk;
}

int Table::PortableThunk(const void* fast, const double* tcp, uint64_t* pairs) noexcept {
  return static_cast<const Table*>(static_cast<const FastPair*>(fast)->owner)
      ->QueryPortable(tcp, pairs);
}

int Table::PortableNotFreeThunk(const void* fast, const double* tcp, uint64_t* pairs) noexcept {
  return static_cast<const Table*>(static_cast<const FastPair*>(fast)->owner)
      ->QueryPortableNotFree(tcp, pairs);
}

int Table::ThreeValuedThunk(const void* fast, const double* tcp, uint64_t* pairs) noexcept {
  const Table* t = static_cast<const Table*>(static_cast<const FastPair*>(fast)->owner);
  uint64_t mask = 0;
  const int rc = t->inner_fn_(&t->fast_, tcp, &mask);
  if (rc != CTAB_COLLISION) {
    if (pairs != nullptr) *pairs = 0;
    return rc;
  }
  return t->ResolveBoundary(tcp, mask, pairs);
}

int Table::ThreeValuedMultiThunk(const void* fast, const double* tcp, uint64_t* pairs) noexcept {
  const FastPair& f = *static_cast<const FastPair*>(fast);
  const Table* t = static_cast<const Table*>(f.owner);
  uint64_t mask = 0;
  uint32_t cells[3 * format::kMaxRobots];
  const int rc = FastMultiNotFree(f, tcp, &mask, cells);
  if (rc != CTAB_COLLISION) {
    if (pairs != nullptr) *pairs = 0;
    return rc;
  }
  return t->ResolveBoundaryAt(tcp, cells, mask, pairs);
}

namespace {

// The cells of n coordinates; true if any is outside or not finite.
// Inline with a constant n (the two-robot fast paths: 6) so the loop
// unrolls. No data-dependent branch: Contains is false for NaN and inf as
// well as outside, so one flag covers every bad coordinate.
inline bool AxisCells(const AxisGrid* axes, size_t n, const double* tcp, uint32_t* cells) noexcept {
  bool bad = false;
  for (size_t i = 0; i < n; ++i) {
    const double p = tcp[i];
    const bool in = axes[i].Contains(p);
    bad |= !in;
    cells[i] = in ? axes[i].CellOf(p) : 0;
  }
  return bad;
}

// AxisCells for the 6 axes of a two-robot table, two axes per SSE2
// instruction: the same IEEE double operations as AxisGrid::Contains and
// CellOf ((p - min) * scale, truncated, clamped to cells - 1), so the same
// cells. Inside the box p - min >= 0, so CellOf's "f <= 0 -> 0" is the
// truncation's own answer, and f <= cells (+ rounding) fits int32.
inline bool AxisCells6(const PackedAxes6& a, const double* tcp, uint32_t* cells) noexcept {
#if defined(__SSE2__)
  __m128i idx[3];
  int in = 3 | 3 << 2 | 3 << 4;
  int got = 0;
  for (int k = 0; k < 3; ++k) {
    const __m128d p = _mm_loadu_pd(tcp + 2 * k);
    const __m128d lo = _mm_load_pd(a.min + 2 * k);
    const __m128d ok = _mm_and_pd(_mm_cmpge_pd(p, lo), _mm_cmple_pd(p, _mm_load_pd(a.max + 2 * k)));
    got |= _mm_movemask_pd(ok) << (2 * k);
    idx[k] = _mm_cvttpd_epi32(_mm_mul_pd(_mm_sub_pd(p, lo), _mm_load_pd(a.scale + 2 * k)));
  }
  // Lanes 0..5: axes 0..5 (cvttpd2dq fills the low two int32 of each).
  __m128i lo4 = _mm_unpacklo_epi64(idx[0], idx[1]);
  const __m128i last4 = _mm_load_si128(reinterpret_cast<const __m128i*>(a.last));
  __m128i over = _mm_cmpgt_epi32(lo4, last4);
  lo4 = _mm_or_si128(_mm_andnot_si128(over, lo4), _mm_and_si128(over, last4));
  __m128i hi2 = idx[2];
  const __m128i last2 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(a.last + 4));
  over = _mm_cmpgt_epi32(hi2, last2);
  hi2 = _mm_or_si128(_mm_andnot_si128(over, hi2), _mm_and_si128(over, last2));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(cells), lo4);
  _mm_storel_epi64(reinterpret_cast<__m128i*>(cells + 4), hi2);
  return got != in;
#else
  bool bad = false;
  for (int i = 0; i < 6; ++i) {
    const double p = tcp[i];
    const bool ok = p >= a.min[i] && p <= a.max[i];
    bad |= !ok;
    const double f = (p - a.min[i]) * a.scale[i];
    const uint32_t j = ok && f > 0.0 ? static_cast<uint32_t>(f) : 0u;
    cells[i] = j <= static_cast<uint32_t>(a.last[i]) ? j : static_cast<uint32_t>(a.last[i]);
  }
  return bad;
#endif
}

// CTAB_E_INVALID if any coordinate is NaN or inf (takes precedence), else
// CTAB_E_OUTSIDE. The slow path, once AxisCells flagged a bad coordinate.
[[gnu::noinline]] int BadCoordinate(const double* tcp, size_t n) noexcept {
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(tcp[i])) return CTAB_E_INVALID;
  }
  return CTAB_E_OUTSIDE;
}

}  // namespace

int Table::CellsOf(const double* tcp, uint32_t* cells) const noexcept {
  const size_t n = view_.axes.size();
  return AxisCells(view_.axes.data(), n, tcp, cells) ? BadCoordinate(tcp, n) : 0;
}

int Table::QueryPortable(const double* tcp, uint64_t* pairs) const noexcept {
  if (!view_.three_valued) return QueryPortableNotFree(tcp, pairs);
  uint64_t mask = 0;
  const int rc = QueryPortableNotFree(tcp, &mask);
  if (rc != CTAB_COLLISION) {
    if (pairs != nullptr) *pairs = 0;
    return rc;
  }
  return ResolveBoundary(tcp, mask, pairs);
}

// Why this is the exact answer: a pair whose cell is not in pairs[k] has
// swept bodies apart, so the exact check says free (the promise of two-valued
// tables); one in colliding[k] has cores that overlap, so every
// configuration of the cell collides (builder/swept/core_bodies.h); the
// rest are the exact check itself, all boundary pairs in one call so that
// robots they share are mapped once. Only inside every workspace (the
// caller got CTAB_COLLISION), so every cell index is valid.
int Table::ResolveBoundary(const double* tcp, uint64_t mask, uint64_t* pairs) const noexcept {
  uint32_t cells[3 * format::kMaxRobots];
  if (CellsOf(tcp, cells) != 0) {
    if (pairs != nullptr) *pairs = 0;
    return CTAB_E_INVALID;  // not reached: the not-free lookup mapped these TCPs
  }
  return ResolveBoundaryAt(tcp, cells, mask, pairs);
}

int Table::ResolveBoundaryAt(const double* tcp, const uint32_t* cells, uint64_t mask,
                             uint64_t* pairs) const noexcept {
  uint64_t out = 0, boundary = 0;
  for (uint64_t m = mask; m != 0; m &= m - 1) {
    const int k = std::countr_zero(m);
    const PairView& p = view_.colliding[k];
    uint32_t c[6];
    std::memcpy(c, cells + 3 * p.robot_a, 3 * sizeof(uint32_t));
    std::memcpy(c + 3, cells + 3 * p.robot_b, 3 * sizeof(uint32_t));
    (CellCollides(p, c) ? out : boundary) |= uint64_t{1} << k;
  }
  if (boundary != 0) out |= exact_->Collisions(tcp, cells, boundary);
  if (pairs != nullptr) *pairs = out;
  return out != 0 ? CTAB_COLLISION : CTAB_FREE;
}

void Table::ResolveBoundaryBatch(size_t n, const double* tcp, int* results,
                                 uint64_t* pairs) const noexcept {
  constexpr int kMaxGroup = 16;
  const int group = std::min(kMaxGroup, ExactFallback::MaxGroup());
  const PairView& colliding = view_.colliding[0];
  uint32_t cells[kMaxGroup][6];
  const uint32_t* cell_of[kMaxGroup];
  const double* query[kMaxGroup];
  size_t at[kMaxGroup];
  int m = 0;
  auto settle = [&] {
    const uint32_t hit = exact_->PairCollisions(0, query, cell_of, m);
    for (int j = 0; j < m; ++j) {
      const bool collides = hit >> j & 1;
      results[at[j]] = collides ? CTAB_COLLISION : CTAB_FREE;
      if (pairs != nullptr) pairs[at[j]] = collides ? 1 : 0;
    }
    m = 0;
  };
  for (size_t i = 0; i < n; ++i) {
    if (results[i] != CTAB_COLLISION) continue;
    const double* q = tcp + 6 * i;
    // Two robots, one pair: robots 0 and 1, so the cells are the pair's
    // cell as they come (ResolveBoundaryAt's copy is the identity);
    // AxisCells6 gives CellsOf's cells, as in the not-free lookup.
    if (AxisCells6(view_.packed, q, cells[m])) {
      results[i] = CTAB_E_INVALID;  // not reached: the not-free lookup mapped these TCPs
      if (pairs != nullptr) pairs[i] = 0;
      continue;
    }
    if (CellCollides(colliding, cells[m])) continue;  // proven: stays CTAB_COLLISION, pair 1
    exact_->PrefetchPair(0, cells[m]);
    cell_of[m] = cells[m];
    query[m] = q;
    at[m] = i;
    if (++m == group) settle();
  }
  if (m > 0) settle();
}

int Table::QueryPortableNotFree(const double* tcp, uint64_t* pairs) const noexcept {
  if (pairs != nullptr) *pairs = 0;
  if (tcp == nullptr) return CTAB_E_INVALID;
  if (two_robots_) [[likely]] {
    // Two robots, one pair: robots 0 and 1 (verified at open), so the 6
    // cells are the pair's cell as they come.
    uint32_t c[6];
    if (AxisCells6(view_.packed, tcp, c)) return BadCoordinate(tcp, 6);
    const PairView& p = view_.pairs[0];
    bool hit;
    switch (p.dims) {
      case 4: hit = CellCollidesAs<4>(p, c); break;
      case 5: hit = CellCollidesAs<5>(p, c); break;
      default: hit = CellCollidesAs<6>(p, c); break;
    }
    if (pairs != nullptr) *pairs = hit;
    return hit ? CTAB_COLLISION : CTAB_FREE;
  }
  return QueryPairs(tcp, pairs);
}

// Out of line: keeps the fast path's frame small (no spills, no big array).
int Table::QueryPairs(const double* tcp, uint64_t* pairs) const noexcept {
  uint32_t cells[3 * format::kMaxRobots];
  const int rc = CellsOf(tcp, cells);
  if (rc != 0) return rc;
  uint64_t mask = 0;
  const size_t n = view_.pairs.size();
  for (size_t k = 0; k < n; ++k) {
    const PairView& p = view_.pairs[k];
    uint32_t c[6];
    std::memcpy(c, cells + 3 * p.robot_a, 3 * sizeof(uint32_t));
    std::memcpy(c + 3, cells + 3 * p.robot_b, 3 * sizeof(uint32_t));
    // Every pair is answered (no early exit): the OR keeps the loop free
    // of a data-dependent branch.
    mask |= uint64_t{CellCollides(p, c)} << k;
  }
  if (pairs != nullptr) *pairs = mask;
  return mask != 0 ? CTAB_COLLISION : CTAB_FREE;
}

inline int Table::FoldedPairCell(const PairView& p, const double* q, uint32_t* c) const noexcept {
  int rc;
  if (two_robots_) {
    // The pair is robots 0 and 1: the 6 cells are its cell.
    rc = AxisCells6(view_.packed, q, c) ? BadCoordinate(q, 6) : 0;
  } else {
    uint32_t cells[3 * format::kMaxRobots];
    rc = CellsOf(q, cells);
    std::memcpy(c, cells + 3 * p.robot_a, 3 * sizeof(uint32_t));
    std::memcpy(c + 3, cells + 3 * p.robot_b, 3 * sizeof(uint32_t));
  }
  if (rc != 0) std::memset(c, 0, 6 * sizeof(uint32_t));  // a valid cell; answer discarded
  FoldCell(p, c);
  return rc;
}

int Table::QueryBatch(size_t n, const double* tcp, int* results, uint64_t* pairs) const noexcept {
  if (results == nullptr || (n > 0 && tcp == nullptr)) return CTAB_E_INVALID;
  if (!view_.three_valued) return QueryBatchNotFree(n, tcp, results, pairs);
  const size_t stride = 3 * view_.robots.size();
  if (view_.pairs.size() != 1 || view_.pairs[0].n == 0) {
    for (size_t i = 0; i < n; ++i) {
      results[i] = Query(tcp + i * stride, pairs != nullptr ? pairs + i : nullptr);
    }
    return 0;
  }
  // One pair: the not-free cells by the two-valued pipeline (which never
  // calls Query for one pair), then the boundary queries (two robots: in
  // groups, ResolveBoundaryBatch; else one at a time); a not-free answer
  // of the single pair has mask 1.
  const int rc = QueryBatchNotFree(n, tcp, results, pairs);
  if (rc != 0) return rc;
  if (two_robots_) {
    ResolveBoundaryBatch(n, tcp, results, pairs);
    return 0;
  }
  for (size_t i = 0; i < n; ++i) {
    if (results[i] != CTAB_COLLISION) continue;
    results[i] = ResolveBoundary(tcp + i * stride, 1, pairs != nullptr ? pairs + i : nullptr);
  }
  return 0;
}

int Table::QueryBatchNotFree(size_t n, const double* tcp, int* results,
                             uint64_t* pairs) const noexcept {
  if (fast_query() && fast_.bitmap != nullptr) {
    return FastBatchBitmap(fast_, n, tcp, results, pairs);  // the kernel's mapping and index
  }
  const size_t stride = 3 * view_.robots.size();
  if (view_.pairs.size() != 1 || view_.pairs[0].n == 0) {
    for (size_t i = 0; i < n; ++i) {
      results[i] = Query(tcp + i * stride, pairs != nullptr ? pairs + i : nullptr);
    }
    return 0;
  }
  // Single pair: a software pipeline over blocks of queries. Each stage
  // issues the loads the next stage needs for every query of the block
  // (directory entry, then the slice word or interval offsets it names),
  // so the cache misses of independent queries overlap instead of queueing.
  // Search entries (boundary blocks of a partial directory) take the plain
  // search in the last stage, unprefetched.
  constexpr size_t kBlock = kBatchBlock;
  const PairView& p = view_.pairs[0];
  if (!p.bitmap.empty()) {
    switch (p.dims) {
      case 4: return QueryBatchBitmap<4>(n, tcp, results, pairs);
      case 5: return QueryBatchBitmap<5>(n, tcp, results, pairs);
      default: return QueryBatchBitmap<6>(n, tcp, results, pairs);
    }
  }
  uint32_t cell[kBlock][6];
  uint64_t code[kBlock];
  uint32_t entry[kBlock];
  int rc[kBlock];
  for (size_t b = 0; b < n; b += kBlock) {
    const size_t m = n - b < kBlock ? n - b : kBlock;
    for (size_t j = 0; j < m; ++j) {
      rc[j] = FoldedPairCell(p, tcp + (b + j) * stride, cell[j]);
      code[j] = KeyCode(p, cell[j]);
      __builtin_prefetch(&p.dir[code[j] >> p.dir_shift]);
    }
    if (p.dims == 4) {
      for (size_t j = 0; j < m; ++j) {
        entry[j] = DirEntry(p, code[j]);
        // A search entry's low bits are a node index, not a payload: use
        // slice 0's so the (harmless) prefetch stays inside the slices.
        const uint32_t payload =
            (entry[j] & kDirSearch) ? p.dir_free_payload : entry[j] & kDirPayloadMask;
        __builtin_prefetch(PayloadReadAddress(p, payload, cell[j]));
      }
    } else if (p.dims == 5) {
      for (size_t j = 0; j < m; ++j) {
        entry[j] = DirEntry(p, code[j]);
        const uint64_t k = (entry[j] & kDirHit) ? entry[j] & kDirPayloadMask : 0;
        __builtin_prefetch(p.interval_offsets + k);
      }
    } else {
      for (size_t j = 0; j < m; ++j) entry[j] = DirEntry(p, code[j]);
    }
    for (size_t j = 0; j < m; ++j) {
      const uint32_t e = entry[j];
      const bool collides = (e & kDirSearch) ? SearchCollides(p, code[j], cell[j], e)
                                             : ResolvedCollides(p, e, cell[j]);
      const int r = rc[j] != 0 ? rc[j] : collides ? CTAB_COLLISION : CTAB_FREE;
      results[b + j] = r;
      if (pairs != nullptr) pairs[b + j] = r == CTAB_COLLISION ? 1 : 0;
    }
  }
  return 0;
}

// QueryBatch of a single pair with a resolved bitmap: two stages, the
// bitmap word of every query of a block prefetched, then read. REQUIRES:
// one pair, n > 0 nodes, its bitmap built.
template <int kDims>
int Table::QueryBatchBitmap(size_t n, const double* tcp, int* results,
                            uint64_t* pairs) const noexcept {
  constexpr size_t kBlock = kBatchBlock;
  const PairView& p = view_.pairs[0];
  const uint64_t* w = p.bitmap.data();
  const size_t stride = 3 * view_.robots.size();
  uint64_t bit[kBlock];
  int rc[kBlock];
  for (size_t b = 0; b < n; b += kBlock) {
    const size_t m = n - b < kBlock ? n - b : kBlock;
    for (size_t j = 0; j < m; ++j) {
      uint32_t c[6];
      rc[j] = FoldedPairCell(p, tcp + (b + j) * stride, c);
      bit[j] = BitmapIndexAs<kDims>(p, KeyCode(p, c), c);
      __builtin_prefetch(w + (bit[j] >> 6));
    }
    for (size_t j = 0; j < m; ++j) {
      const bool collides = BitmapBit(w, bit[j]);
      const int r = rc[j] != 0 ? rc[j] : collides ? CTAB_COLLISION : CTAB_FREE;
      results[b + j] = r;
      if (pairs != nullptr) pairs[b + j] = r == CTAB_COLLISION ? 1 : 0;
    }
  }
  return 0;
}

}  // namespace ctab::rt
