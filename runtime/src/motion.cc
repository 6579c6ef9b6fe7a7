// ctab_query_motion: a supercover walk of the straight 6D segment of each
// pair through the cell grid.
//
// Why it is conservative. Every TCP moves linearly, so along each 6D axis
// the cell index CellOf(p(t)) moves monotonically from CellOf(from) to
// CellOf(to) (CellOf is monotone in p, even in floating point), one step per
// crossed cell boundary. The only thing floating point can get wrong is the
// ORDER of crossings on different axes (and which of two crossings at the
// same instant comes first, i.e. the segment passing through a corner or
// edge of the grid). So each crossing's time t in [0, 1] is computed with an
// error bound tol (below), crossings are merged in order of t - tol, and
// crossings whose windows [t - tol, t + tol] overlap form one group. For a
// group every combination of "before" and "after" on its axes, i.e. the
// whole box of cells between the cell before and the cell after the group,
// is looked up. Every cell that contains a point of the real segment is
// therefore looked up, and since the builder marks a cell colliding if any
// configuration in the closed cell collides (docs/cell-model.md Section 6), the walk says
// free only if no configuration on the segment can collide. Crossings that
// coincide exactly (corners) always form a group, so a segment that only
// touches a colliding cell at its corner reports the collision.
//
// Error bound: f = (p - min) * scale is computed with absolute error at most
// delta = 4 eps ((|p| + |min|) scale + |f| + 1) (two roundings, generously
// rounded up), so t = (b - f0) * (1 / (f1 - f0)) is off by at most about
// 3 delta / |f1 - f0| plus its own rounding (three roundings, each at most
// eps / 2 relative, of a t in [0, 1]: under 2 eps); tol = 4 delta /
// |f1 - f0| + 4 eps. The times of one axis are monotone in b (fl of a
// subtraction and of a product with a constant are monotone), which the
// jump below relies on.
#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "ctab/ctab.h"
#include "runtime/src/motion_advance.h"
#include "runtime/src/motion_coarse.h"
#include "runtime/src/pair_bitmap.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"

namespace ctab::rt {
namespace {

// Selects without branches: the walk's data-dependent choices (which axis
// crosses next, where a jump lands) mispredict, for a new motion finds the
// predictor cold. Min and Max are minsd and maxsd (GCC compiles the plain
// selects against a constant to branches, and std::fmin to a call into
// libm); no operand is ever NaN (both ends of the motion are finite and
// inside the workspaces).
inline double Min(double a, double b) {
#if defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(a), _mm_set_sd(b)));  // a < b ? a : b
#else
  return a < b ? a : b;
#endif
}
inline double Max(double a, double b) {
#if defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(a), _mm_set_sd(b)));  // a > b ? a : b
#else
  return a > b ? a : b;
#endif
}
// a if c, else b.
inline int64_t Pick(bool c, int64_t a, int64_t b) { return b ^ ((a ^ b) & -int64_t{c}); }
// +inf if c, else t, without arithmetic (t may be -inf or NaN: t + inf
// would be NaN).
inline double InfOr(bool c, double t) {
  return std::bit_cast<double>(Pick(c, std::bit_cast<int64_t>(double{INFINITY}), std::bit_cast<int64_t>(t)));
}

// Every field is set by SegmentCollides (no default member initialisers:
// six of these per pair per motion would be zeroed for nothing).
struct AxisWalk {
  int64_t cur;  // cell index now
  int64_t end;  // cell index at `to`
  int64_t up;   // 1 if dir > 0, else 0
  int dir;      // +1, -1, or 0 when cur == end from the start
  double f0, df, inv_df, tol;
  // The computed time of the crossing out of cell `from` (towards end).
  double CrossingTimeFrom(int64_t from) const {
    const double b = static_cast<double>(from + up);
    const double t = (b - f0) * inv_df;
    return Min(Max(t, 0.0), 1.0);  // t < 0 ? 0 : t > 1 ? 1 : t
  }
  double CrossingTime() const { return CrossingTimeFrom(cur); }
};

// The six axes of one pair's walk, with each axis's next crossing kept
// beside them (one array each, so that the search for the earliest is a
// few vector instructions).
struct Walk {
  AxisWalk ax[6];
  alignas(16) double lo[6];  // window start of the next crossing (+inf when done)
  double t[6];               // its computed time, ax[m].CrossingTime() (when not done)
  // Sets lo[m] and t[m] from ax[m].cur: called whenever it changes.
  void Update(int m) {
    const AxisWalk& w = ax[m];
    t[m] = w.CrossingTime();
    lo[m] = InfOr(w.cur == w.end, t[m] - w.tol);
  }
};

// The axis whose next crossing window starts first (the lowest such axis
// on a tie; -1 if none is left), its start in *best. No lo is NaN (a
// crossing time is clamped to [0, 1] by maxsd and minsd, which give a
// NaN's other operand; a done axis is +inf).
inline int NextCrossing(const double* lo, double* best) noexcept {
#if defined(__SSE2__)
  const __m128d a = _mm_load_pd(lo), b = _mm_load_pd(lo + 2), c = _mm_load_pd(lo + 4);
  __m128d m = _mm_min_pd(_mm_min_pd(a, b), c);
  m = _mm_min_sd(m, _mm_unpackhi_pd(m, m));
  const __m128d all = _mm_unpacklo_pd(m, m);
  const int eq = _mm_movemask_pd(_mm_cmpeq_pd(a, all)) |
                 _mm_movemask_pd(_mm_cmpeq_pd(b, all)) << 2 |
                 _mm_movemask_pd(_mm_cmpeq_pd(c, all)) << 4;
  *best = _mm_cvtsd_f64(m);
  return *best == INFINITY ? -1 : std::countr_zero(static_cast<unsigned>(eq));
#else
  int j = 0;
  double b = lo[0];
  for (int m = 1; m < 6; ++m) {
    if (lo[m] < b) {
      b = lo[m];
      j = m;
    }
  }
  *best = b;
  return b == INFINITY ? -1 : j;
#endif
}

// The jump through a box Q of free cells containing the walk's current
// cell (a clear coarse cell of motion_coarse.h, or the box of clear coarse
// cells its clearance gives). T is the earliest window start of any
// crossing out of Q. Each axis skips the crossings whose whole window ends
// before T: in the real segment they all happen before it leaves Q, so
// until then it stays in Q's free cells, and from the state after them the
// walk goes on as it would from any state (its argument above covers
// every order of the remaining crossings within their windows, which
// includes the real one). Crossings of one axis have monotone computed
// times (above), so the skipped ones are a prefix and never include the
// axis's own crossing out of Q (whose window starts at T or later).
//
// ExitStart: T for the box of fine cells [lo[m], hi[m]] per axis (+inf if
// the segment ends in Q: no crossing out of it is left). Selects rather
// than branches per axis (as NextCrossing): an axis that is done (cur ==
// end) or ends in Q along m has no crossing out of Q.
inline double ExitStart(const AxisWalk* ax, const int64_t* lo, const int64_t* hi) noexcept {
  double T = INFINITY;
  for (int m = 0; m < 6; ++m) {
    const AxisWalk& w = ax[m];
    // The last cell of Q along the walk's direction: its crossing is the
    // crossing out of Q. The end lies in Q along m if it is not beyond
    // that edge (also when done: cur == end, in Q).
    const int64_t edge = Pick(w.up != 0, hi[m], lo[m]);
    const bool in_q = (w.end - edge) * (2 * w.up - 1) <= 0;
    // Min(candidate, T): a NaN candidate leaves T (as fmin would).
    T = Min(InfOr(in_q, w.CrossingTimeFrom(edge) - w.tol), T);
  }
  return T;
}

// The box of fine cells of the coarse cell of `cur` with shifts sh.
inline void CoarseBox(const AxisWalk* ax, const int* sh, int64_t* lo, int64_t* hi) noexcept {
  for (int m = 0; m < 6; ++m) {
    lo[m] = (ax[m].cur >> sh[m]) << sh[m];
    hi[m] = lo[m] + (int64_t{1} << sh[m]) - 1;
  }
}

// Skips, on every axis, the crossings whose window ends before T (finite).
inline void SkipBefore(Walk& wk, double T) noexcept {
  for (int m = 0; m < 6; ++m) {
    AxisWalk& w = wk.ax[m];
    // The crossings ok(i) of the axis (i = 0 the next one) whose windows
    // end before T are a prefix (the times are monotone); it is found from
    // an estimate in real arithmetic corrected by the exact test, so the
    // estimate only saves work and ok alone decides. At most the axis's
    // crossings before its end (none when done: n = 0), and never its
    // crossing out of Q (whose window starts at T or later).
    // The estimate: crossing i's boundary lies before (T - tol) df + f0
    // for i < e, so k = ceil(e), computed as floor(e + 1) of e clamped to
    // [-1, n - 1] (they differ only at integers, which ok corrects).
    auto ok = [&](int64_t i) { return w.CrossingTimeFrom(w.cur + w.dir * i) + w.tol < T; };
    const int64_t sign = 2 * w.up - 1;
    const int64_t n = (w.end - w.cur) * sign;  // 0 when done (also dir == 0)
    const double x = (T - w.tol) * w.df;
    const double c = static_cast<double>(w.cur);
    const double e = static_cast<double>(sign) * (x + w.f0 - c) - static_cast<double>(w.up);
    int64_t k = static_cast<int64_t>(Max(Min(e, static_cast<double>(n - 1)), -1.0) + 1.0);
    // `&`, not `&&`: the tests run either way (ok of index -1 or n is just
    // a number), so the only branch is whether the estimate was off.
    while ((k > 0) & !ok(k - 1)) --k;
    while ((k < n) & ok(k)) ++k;
    w.cur += w.dir * k;
    wk.Update(m);
  }
}

// The jump from a free cell whose coarse cell is clear at `level` (>= 0)
// of cm: through that coarse cell, or through the larger box the clearance
// gives (whichever lets the segment go further). False if the segment
// ends in the box. The clearance box is clipped to the grid (the segment
// never leaves it).
bool JumpFromFreeCell(Walk& wk, const CoarseMap& cm, int level, const uint32_t* cur) noexcept {
  const AxisWalk* ax = wk.ax;
  int64_t lo[6], hi[6];
  CoarseBox(ax, cm.level[level].shift.data(), lo, hi);
  // A segment that ends in Q (most of the sim's short ones) is free: the
  // same as ExitStart's +inf, found with integer compares alone.
  bool ends_in_q = true;
  for (int m = 0; m < 6; ++m) ends_in_q &= lo[m] <= ax[m].end && ax[m].end <= hi[m];
  if (ends_in_q) return false;
  // Only when the clearance level's cell is clear (the levels nest: a
  // coarse cell is clear only if all its halves are), so the finest level
  // alone does not read the clearance (a cache miss, r would be -1).
  const int r = level <= kClearanceLevel ? cm.ClearRadius(cur) : -1;
  // When Q is the clearance level's cell, the clearance box (r > 0) holds
  // it: on every axis its far edge is at or beyond Q's, so its exit comes
  // no earlier (the times are monotone), and the box alone decides.
  double T = -INFINITY;
  if (level != kClearanceLevel || r <= 0) {
    T = ExitStart(ax, lo, hi);
    if (T == INFINITY) return false;
  }
  if (r > 0) {
    const uint32_t* cells = cm.cells.data();
    const int* sh = cm.level[kClearanceLevel].shift.data();
    for (int m = 0; m < 6; ++m) {
      const int64_t q = ax[m].cur >> sh[m];
      lo[m] = std::max<int64_t>(q - r, 0) << sh[m];
      hi[m] = std::min<int64_t>((q + r + 1) << sh[m], cells[m]) - 1;
    }
    const double Tb = ExitStart(ax, lo, hi);
    if (Tb == INFINITY) return false;
    T = Max(T, Tb);
  }
  SkipBefore(wk, T);
  return true;
}

double ErrorOfF(double p, const AxisGrid& g, double f) {
  return 4 * DBL_EPSILON * ((std::fabs(p) + std::fabs(g.min)) * g.scale + std::fabs(f) + 1);
}

// What the cells of a stretch of the segment say for one pair (ordered:
// the stretch of two cells says the larger).
enum class Stretch { kFree, kBoundary, kColliding };

// A three-valued pair's boundary cells, decided by conservative advancement
// over the stretches of s that hold them. Null for two-valued tables, where
// every not-free cell counts as colliding.
struct BoundaryResolver {
  const PairView* colliding = nullptr;  // the pair's proven colliding cells
  const MotionAdvance* advance = nullptr;
  int pair = 0;
  const double* from = nullptr;  // the whole motion, 3 per robot
  const double* to = nullptr;
  AdvanceState state;
  // True if the pair is proven apart for s in [lo, hi].
  bool Apart(double lo, double hi) {
    return advance->ProveFree(pair, from, to, lo, hi, &state);
  }
};

// CellCollides, reading the bitmap's block summary first (pair_bitmap.h):
// the summary stays in L1/L2 where the bitmap is mostly a DRAM access,
// and the walk's cells are scattered over it.
inline bool NotFree(const PairView& p, const uint32_t* c_in) noexcept {
  if (p.n == 0) return false;
  if (p.bitmap.empty() || p.summary.empty()) return CellCollides(p, c_in);
  uint32_t c[6];
  for (int i = 0; i < 6; ++i) c[i] = c_in[i];
  FoldCell(p, c);
  const uint64_t i = BitmapIndex(p, KeyCode(p, c), c);
  const uint32_t state = SummaryState(p.summary.data(), i >> p.summary_shift);
  if (state != kSummaryMixed) return state == kSummaryCollides;
  return BitmapBit(p.bitmap.data(), i);
}

// *free_level (if not null): the coarsest level whose coarse cell of c is
// clear, or -1 (also without a map), for the walk's jump.
inline Stretch CellStretch(const PairView& p, const CoarseMap* cm, const BoundaryResolver* b,
                           const uint32_t* c, int* free_level = nullptr) noexcept {
  const int l = cm != nullptr ? cm->FreeLevel(c) : -1;
  if (free_level != nullptr) *free_level = l;
  if (l >= 0) return Stretch::kFree;
  if (!NotFree(p, c)) return Stretch::kFree;
  if (b == nullptr || CellCollides(*b->colliding, c)) return Stretch::kColliding;
  return Stretch::kBoundary;
}

// Looks up every cell of the box between lo[j] and hi[j] (inclusive) on
// axes in `axes_mask`, other axes fixed at base: kColliding on the first
// colliding cell, else kBoundary if any cell is one.
Stretch BoxStretch(const PairView& p, const CoarseMap* cm, const BoundaryResolver* b,
                   const uint32_t* base, const int64_t* lo, const int64_t* hi,
                   unsigned axes_mask) noexcept {
  uint32_t c[6];
  for (int j = 0; j < 6; ++j) c[j] = static_cast<uint32_t>((axes_mask >> j) & 1 ? lo[j] : base[j]);
  Stretch out = Stretch::kFree;
  while (true) {
    const Stretch s = CellStretch(p, cm, b, c);
    if (s == Stretch::kColliding) return s;
    if (s == Stretch::kBoundary) out = s;
    int j = 0;
    for (; j < 6; ++j) {  // odometer over the box
      if (!((axes_mask >> j) & 1)) continue;
      if (static_cast<int64_t>(c[j]) < hi[j]) {
        ++c[j];
        break;
      }
      c[j] = static_cast<uint32_t>(lo[j]);
    }
    if (j == 6) return out;
  }
}

bool SegmentCollides(const PairView& p, const RobotView& ra, const RobotView& rb,
                     const double* from_a, const double* to_a, const double* from_b,
                     const double* to_b, const uint32_t* c_from, const uint32_t* c_to,
                     const CoarseMap* cm, BoundaryResolver* resolver) noexcept {
  Walk wk;
  AxisWalk* ax = wk.ax;
  uint32_t cell[6];
  for (int j = 0; j < 6; ++j) {
    // Plain locals, not `(j < 3 ? from_a : from_b)[j % 3]`: GCC 12 with
    // -fsanitize=shift/signed-integer-overflow/integer-divide-by-zero reads
    // the wrong element from that expression (seen in the sanitizer build).
    const bool on_a = j < 3;
    const int axis = on_a ? j : j - 3;
    const AxisGrid& g = (on_a ? ra : rb).axis[axis];
    const double* from_r = on_a ? from_a : from_b;
    const double* to_r = on_a ? to_a : to_b;
    const double p0 = from_r[axis], p1 = to_r[axis];
    AxisWalk& w = ax[j];
    w.cur = c_from[j];
    w.end = c_to[j];
    cell[j] = c_from[j];
    w.dir = w.end > w.cur ? 1 : w.end < w.cur ? -1 : 0;
    w.up = w.dir > 0 ? 1 : 0;
    w.f0 = (p0 - g.min) * g.scale;
    const double f1 = (p1 - g.min) * g.scale;
    w.df = f1 - w.f0;
    w.inv_df = 0;
    w.tol = 0;
    if (w.dir != 0) {
      // Different cells imply different f, so df != 0; guard anyway.
      const double delta = std::fmax(ErrorOfF(p0, g, w.f0), ErrorOfF(p1, g, f1));
      const double adf = std::fabs(w.df);
      w.tol = adf > 0 ? 4 * delta / adf + 4 * DBL_EPSILON : 1.0;
      if (w.df == 0) w.df = w.dir;  // unreachable in exact terms; keeps t finite
      w.inv_df = 1 / w.df;
    }
    wk.Update(j);
  }
  // The current piece: s from piece_lo to the next group's window start.
  int piece_level;  // the piece's cell's clear coarse level, or -1
  Stretch piece = CellStretch(p, cm, resolver, cell, &piece_level);
  if (piece == Stretch::kColliding) return true;
  double piece_lo = 0;
  while (true) {
    // In a free coarse cell wide enough to repay it: skip the crossings
    // inside it.
    if (piece_level >= 0 && piece_level < cm->jump_levels) {
      if (!JumpFromFreeCell(wk, *cm, piece_level, cell)) return false;
      for (int m = 0; m < 6; ++m) cell[m] = static_cast<uint32_t>(ax[m].cur);
    }
    // Next crossing: the smallest window start.
    double best;
    int j = NextCrossing(wk.lo, &best);
    if (piece == Stretch::kBoundary && !resolver->Apart(piece_lo, j < 0 ? 1.0 : best)) return true;
    if (j < 0) return false;
    const double group_lo = best;
    uint32_t after[6];
    std::memcpy(after, cell, sizeof after);
    unsigned mask = 0;
    double group_hi = -INFINITY;
    while (j >= 0) {
      AxisWalk& w = ax[j];
      group_hi = Max(group_hi, wk.t[j] + w.tol);
      w.cur += w.dir;
      wk.Update(j);
      mask |= 1u << j;
      after[j] = static_cast<uint32_t>(w.cur);
      // The next crossing joins the group if its window overlaps.
      j = NextCrossing(wk.lo, &best);
      if (j >= 0 && best > group_hi) j = -1;
    }
    int next_level;
    const Stretch next = CellStretch(p, cm, resolver, after, &next_level);
    if (next == Stretch::kColliding) return true;
    // A group of one crossing: its box is the cell before (the piece) and
    // the cell after (next), both looked up already. Else the box between
    // them on the group's axes (each axis moves monotonically, so its
    // cells in the group lie between the two).
    Stretch box;
    if ((mask & (mask - 1)) == 0) {
      box = std::max(piece, next);
    } else {
      int64_t lo_box[6], hi_box[6];
      for (int m = 0; m < 6; ++m) {
        lo_box[m] = std::min(cell[m], after[m]);
        hi_box[m] = std::max(cell[m], after[m]);
      }
      box = BoxStretch(p, cm, resolver, cell, lo_box, hi_box, mask);
    }
    if (box == Stretch::kColliding) return true;
    if (box == Stretch::kBoundary && !resolver->Apart(group_lo, group_hi)) return true;
    std::memcpy(cell, after, sizeof cell);
    piece = next;
    piece_level = next_level;
    piece_lo = group_hi;
  }
}

}  // namespace

int Table::QueryMotion(const double* from, const double* to, uint64_t* pairs) const noexcept {
  if (pairs != nullptr) *pairs = 0;
  if (from == nullptr || to == nullptr) return CTAB_E_INVALID;
  uint32_t c_from[3 * format::kMaxRobots], c_to[3 * format::kMaxRobots];
  const int r0 = CellsOf(from, c_from), r1 = CellsOf(to, c_to);
  if (r0 == CTAB_E_INVALID || r1 == CTAB_E_INVALID) return CTAB_E_INVALID;
  if (r0 != 0 || r1 != 0) return CTAB_E_OUTSIDE;  // workspaces are boxes: inside at both ends = inside throughout
  uint64_t mask = 0;
  int steps_left = kMaxMotionSteps;  // shared by the pairs of this motion
  MotionScratch scratch;              // so are the robots' bodies at s = 0
  for (size_t k = 0; k < view_.pairs.size(); ++k) {
    const PairView& p = view_.pairs[k];
    BoundaryResolver resolver;
    if (advance_ != nullptr) {
      resolver.colliding = &view_.colliding[k];
      resolver.advance = advance_.get();
      resolver.state.exact = exact_.get();
      resolver.state.cells_from = c_from;
      resolver.state.cells_to = c_to;
      resolver.pair = static_cast<int>(k);
      resolver.from = from;
      resolver.to = to;
      resolver.state.steps_left = &steps_left;
      resolver.state.scratch = &scratch;
    }
    uint32_t cf[6], ct[6];
    std::memcpy(cf, c_from + 3 * p.robot_a, 12);
    std::memcpy(cf + 3, c_from + 3 * p.robot_b, 12);
    std::memcpy(ct, c_to + 3 * p.robot_a, 12);
    std::memcpy(ct + 3, c_to + 3 * p.robot_b, 12);
    if (SegmentCollides(p, view_.robots[p.robot_a], view_.robots[p.robot_b], from + 3 * p.robot_a,
                        to + 3 * p.robot_a, from + 3 * p.robot_b, to + 3 * p.robot_b, cf, ct,
                        k < coarse_.size() && !coarse_[k].empty() ? &coarse_[k] : nullptr,
                        advance_ != nullptr ? &resolver : nullptr)) {
      mask |= uint64_t{1} << k;
      if (pairs == nullptr) break;
    }
  }
  if (pairs != nullptr) *pairs = mask;
  return mask != 0 ? CTAB_COLLISION : CTAB_FREE;
}

}  // namespace ctab::rt
