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
// rounded up), so t = (b - f0) / (f1 - f0) is off by at most about
// 3 delta / |f1 - f0| plus its own rounding; tol = 4 delta / |f1 - f0| + 4 eps.
#include <cfloat>
#include <cmath>
#include <cstring>

#include "ctab/ctab.h"
#include "runtime/src/motion_advance.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"

namespace ctab::rt {
namespace {

struct AxisWalk {
  int64_t cur = 0;  // cell index now
  int64_t end = 0;  // cell index at `to`
  int dir = 0;      // +1, -1, or 0 when cur == end from the start
  double f0 = 0, df = 0, tol = 0;
  // Window start of the next crossing (+inf when the axis is done).
  double next_lo() const {
    if (cur == end) return INFINITY;
    return CrossingTime() - tol;
  }
  double CrossingTime() const {
    const double b = static_cast<double>(dir > 0 ? cur + 1 : cur);
    double t = (b - f0) / df;
    return t < 0 ? 0 : t > 1 ? 1 : t;
  }
};

double ErrorOfF(double p, const AxisGrid& g, double f) {
  return 4 * DBL_EPSILON * ((std::fabs(p) + std::fabs(g.min)) * g.scale + std::fabs(f) + 1);
}

// What the cells of a stretch of the segment say for one pair.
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

inline Stretch CellStretch(const PairView& p, const BoundaryResolver* b, const uint32_t* c) noexcept {
  if (!CellCollides(p, c)) return Stretch::kFree;
  if (b == nullptr || CellCollides(*b->colliding, c)) return Stretch::kColliding;
  return Stretch::kBoundary;
}

// Looks up every cell of the box between lo[j] and hi[j] (inclusive) on
// axes in `axes_mask`, other axes fixed at base: kColliding on the first
// colliding cell, else kBoundary if any cell is one.
Stretch BoxStretch(const PairView& p, const BoundaryResolver* b, const uint32_t* base,
                   const int64_t* lo, const int64_t* hi, unsigned axes_mask) noexcept {
  uint32_t c[6];
  for (int j = 0; j < 6; ++j) c[j] = static_cast<uint32_t>((axes_mask >> j) & 1 ? lo[j] : base[j]);
  Stretch out = Stretch::kFree;
  while (true) {
    const Stretch s = CellStretch(p, b, c);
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
                     BoundaryResolver* resolver) noexcept {
  AxisWalk ax[6];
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
    w.f0 = (p0 - g.min) * g.scale;
    const double f1 = (p1 - g.min) * g.scale;
    w.df = f1 - w.f0;
    if (w.dir != 0) {
      // Different cells imply different f, so df != 0; guard anyway.
      const double delta = std::fmax(ErrorOfF(p0, g, w.f0), ErrorOfF(p1, g, f1));
      const double adf = std::fabs(w.df);
      w.tol = adf > 0 ? 4 * delta / adf + 4 * DBL_EPSILON : 1.0;
      if (w.df == 0) w.df = w.dir;  // unreachable in exact terms; keeps t finite
    }
  }
  // The current piece: s from piece_lo to the next group's window start.
  Stretch piece = CellStretch(p, resolver, cell);
  if (piece == Stretch::kColliding) return true;
  double piece_lo = 0;
  while (true) {
    // Next crossing: the smallest window start.
    int j = -1;
    double best = INFINITY;
    for (int m = 0; m < 6; ++m) {
      const double lo = ax[m].next_lo();
      if (lo < best) {
        best = lo;
        j = m;
      }
    }
    if (piece == Stretch::kBoundary && !resolver->Apart(piece_lo, j < 0 ? 1.0 : best)) return true;
    if (j < 0) return false;
    const double group_lo = best;
    int64_t lo_box[6], hi_box[6];
    unsigned mask = 0;
    for (int m = 0; m < 6; ++m) lo_box[m] = hi_box[m] = cell[m];
    double group_hi = -INFINITY;
    while (j >= 0) {
      AxisWalk& w = ax[j];
      group_hi = std::fmax(group_hi, w.CrossingTime() + w.tol);
      w.cur += w.dir;
      mask |= 1u << j;
      if (w.cur < lo_box[j]) lo_box[j] = w.cur;
      if (w.cur > hi_box[j]) hi_box[j] = w.cur;
      // The next crossing joins the group if its window overlaps.
      j = -1;
      best = INFINITY;
      for (int m = 0; m < 6; ++m) {
        const double lo = ax[m].next_lo();
        if (lo < best) {
          best = lo;
          j = m;
        }
      }
      if (j >= 0 && best > group_hi) j = -1;
    }
    const Stretch box = BoxStretch(p, resolver, cell, lo_box, hi_box, mask);
    if (box == Stretch::kColliding) return true;
    if (box == Stretch::kBoundary && !resolver->Apart(group_lo, group_hi)) return true;
    for (int m = 0; m < 6; ++m) cell[m] = static_cast<uint32_t>(ax[m].cur);
    piece = CellStretch(p, resolver, cell);
    if (piece == Stretch::kColliding) return true;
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
  for (size_t k = 0; k < view_.pairs.size(); ++k) {
    const PairView& p = view_.pairs[k];
    BoundaryResolver resolver;
    if (advance_ != nullptr) {
      resolver.colliding = &view_.colliding[k];
      resolver.advance = advance_.get();
      resolver.pair = static_cast<int>(k);
      resolver.from = from;
      resolver.to = to;
      resolver.state.steps_left = &steps_left;
    }
    uint32_t cf[6], ct[6];
    std::memcpy(cf, c_from + 3 * p.robot_a, 12);
    std::memcpy(cf + 3, c_from + 3 * p.robot_b, 12);
    std::memcpy(ct, c_to + 3 * p.robot_a, 12);
    std::memcpy(ct + 3, c_to + 3 * p.robot_b, 12);
    if (SegmentCollides(p, view_.robots[p.robot_a], view_.robots[p.robot_b], from + 3 * p.robot_a,
                        to + 3 * p.robot_a, from + 3 * p.robot_b, to + 3 * p.robot_b, cf, ct,
                        advance_ != nullptr ? &resolver : nullptr)) {
      mask |= uint64_t{1} << k;
      if (pairs == nullptr) break;
    }
  }
  if (pairs != nullptr) *pairs = mask;
  return mask != 0 ? CTAB_COLLISION : CTAB_FREE;
}

}  // namespace ctab::rt
