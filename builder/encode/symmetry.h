// Symmetry folding of a pair's table (docs/cell-model.md Section 6).
//
// A pair may be stored folded (common/format/table_content.h, PairTable::folded:
// only cells with a.y index < n_y / 2 are stored, queries in the other half
// are answered at the reflected cell a.y -> n_y-1-a.y, b.y -> n_y-1-b.y) when
// the reflection y -> -y in both robots' base frames is one world reflection
// that maps the pair's collision set onto itself and the grid cells onto grid
// cells. symmetry.cc gives the argument and DecideFold checks its conditions.
#ifndef CTAB_BUILDER_ENCODE_SYMMETRY_H_
#define CTAB_BUILDER_ENCODE_SYMMETRY_H_

#include <string>

#include "builder/config/cell_config.h"

namespace ctab {

struct FoldDecision {
  bool fold = false;
  std::string reason;
};  // reason: why (not)

// Whether pair (a, b) of `config` may be stored folded: reflection y -> -y in both robots'
// base frames maps the pair's collision set onto itself AND the grid cells onto grid cells.
// Does not look at config.table.symmetry (the caller applies `symmetry: off`).
// REQUIRES: config validated, 0 <= robot_a, robot_b < robots.size(), a != b.
// Thread-safe (pure function).
FoldDecision DecideFold(const CellConfig& config, int robot_a, int robot_b);

}  // namespace ctab

#endif  // CTAB_BUILDER_ENCODE_SYMMETRY_H_
