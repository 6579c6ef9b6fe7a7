// The grid mapping of docs/cell-model.md Section 6, shared by the builder (which decides
// what each cell promises) and the runtime (which picks the cell of a query).
// Both sides must call exactly this function: the builder's cell-swept bodies
// are padded to cover any rounding in it (see builder/swept/swept_bodies.h).
#ifndef CTAB_COMMON_GRID_H_
#define CTAB_COMMON_GRID_H_

#include <cmath>
#include <cstdint>

namespace ctab {

// One axis of one robot's workspace box, cut into `cells` equal cells.
struct AxisGrid {
  double min = 0.0;
  double max = 1.0;
  uint32_t cells = 1;
  double scale = 1.0;  // cells / (max - min), precomputed once

  AxisGrid() = default;
  AxisGrid(double lo, double hi, uint32_t n) : min(lo), max(hi), cells(n), scale(n / (hi - lo)) {}

  double cell_size() const { return (max - min) / cells; }
  // Lower and upper edge of cell j (the builder samples [lower, upper]).
  double lower(uint32_t j) const { return min + (max - min) * (static_cast<double>(j) / cells); }
  double upper(uint32_t j) const { return min + (max - min) * (static_cast<double>(j + 1) / cells); }

  // True if p lies in the closed box [min, max]; false for NaN.
  bool Contains(double p) const { return p >= min && p <= max; }

  // floor((p - min) / cell_size), clamped to [0, cells - 1] (p == max maps to
  // the last cell). REQUIRES: Contains(p).
  uint32_t CellOf(double p) const {
    double f = (p - min) * scale;
    uint32_t j = f <= 0.0 ? 0u : static_cast<uint32_t>(f);
    return j < cells ? j : cells - 1;
  }
};

// The largest (|min| + |max|) * scale of an axis, in cells: the motion
// walk's rounding bound (runtime/src/motion.cc) grows with it, and 2^24
// keeps a crossing's time window below 1e-7 while admitting a 1 mm cell
// 16 km from the base (shipped cells: about 2^5).
inline constexpr double kMaxAxisCellsFromOrigin = 16777216.0;

// Why AxisGrid(lo, hi, n) cannot be trusted to map every p in [lo, hi] to
// a cell, or nullptr if it can. CellOf and the query kernels truncate
// (p - min) * scale to 32 bits: that is exact only when max - min and
// scale are finite and positive (a subnormal width makes scale infinite,
// the truncation then gives 2^31; an overflowing width makes scale 0 and
// every p cell 0).
inline const char* AxisGridFlaw(double lo, double hi, uint32_t n) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi)) return "bounds not finite with min < max";
  if (n < 1) return "no cells";
  const double width = hi - lo;
  if (!(std::isfinite(width) && width > 0.0)) return "width max - min not finite and positive";
  const double scale = n / width;
  if (!(std::isfinite(scale) && scale > 0.0)) {
    return "cell scale cells / (max - min) not finite and positive";
  }
  if (!((std::fabs(lo) + std::fabs(hi)) * scale <= kMaxAxisCellsFromOrigin)) {
    return "bounds more than 2^24 cells from the origin";
  }
  return nullptr;
}

}  // namespace ctab

#endif  // CTAB_COMMON_GRID_H_
