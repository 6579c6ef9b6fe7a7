// The per-robot-cell body bounds a three-valued table carries (its
// CELL_BOUNDS section; common/model/cell_bounds.h says how the exact check
// uses them and why that changes no answer): for every robot and grid
// cell, each body's swept world AABB (SweptBounds over the padded grid
// cell box), quantised outward onto one byte grid per world axis shared
// by every robot. A cell that is not proven reachable for every TCP
// stores the whole grid for every body, so the check computes every body
// there. Deterministic: the same bytes for every build route and thread
// count.
#ifndef CTAB_BUILDER_SAMPLE_CELL_BOUNDS_H_
#define CTAB_BUILDER_SAMPLE_CELL_BOUNDS_H_

#include "common/format/table_content.h"
#include "common/model/cell.h"

namespace ctab {

// Sub-boxes per axis of each cell's SweptBounds (tighter is slower).
inline constexpr int kCellBoundsSubdivisions = 2;

// REQUIRES: config validated. `threads`: OpenMP threads (0 = all).
CellBoundsContent ComputeCellBounds(const CellConfig& config, int threads);

// Whether every TCP of `robot`'s grid cell `cell` is proven reachable for
// every arm (the proof of builder/config/reachability.h on the padded cell
// box): only then may the exact check leave an arm's inverse kinematics out.
bool CellProvenReachable(const RobotConfig& robot, const std::array<uint32_t, 3>& grid,
                         const std::array<uint32_t, 3>& cell);

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_CELL_BOUNDS_H_
