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

}  // namespace ctab

#endif  // CTAB_COMMON_GRID_H_
