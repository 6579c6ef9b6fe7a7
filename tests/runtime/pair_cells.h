// Walks every 6D cell of a pair for the runtime's cell-by-cell tests
// (directory_test, bitmap_test): the full, unfolded index ranges, so a
// folded pair is asked about both halves, as queries would.
#ifndef CTAB_TESTS_RUNTIME_PAIR_CELLS_H_
#define CTAB_TESTS_RUNTIME_PAIR_CELLS_H_

#include <array>
#include <cstdint>

#include "runtime/src/table_view.h"

namespace ctab::testing {

// Calls f(c) for every 6D cell c (uint32_t[6]) of pair p; grid_y is the
// table's full y cell count (p.axis_cells holds the folded one).
template <typename F>
void ForEachCell(const rt::PairView& p, uint32_t grid_y, F f) {
  std::array<uint32_t, 6> n = p.axis_cells;
  if (p.folded) n[1] = n[4] = grid_y;
  uint32_t c[6] = {};
  while (true) {
    f(c);
    int j = 0;
    for (; j < 6; ++j) {
      if (++c[j] < n[j]) break;
      c[j] = 0;
    }
    if (j == 6) return;
  }
}

}  // namespace ctab::testing

#endif  // CTAB_TESTS_RUNTIME_PAIR_CELLS_H_
