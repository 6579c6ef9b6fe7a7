// Turns a built (two-valued) table into a three-valued one: per pair, the
// subset of its not-free cells proven colliding (colliding_cells.h),
// encoded in the pair's layout with the same encoder and no clustering,
// the exact model of the cell (TableContent::model) and its per-robot-cell
// body bounds (TableContent::cell_bounds, builder/sample/cell_bounds.h).
//
// Invariant: content->pairs is not touched (its bytes stay those of the
// two-valued build); content->colliding[k] holds only cells of pairs[k]
// that every configuration collides in, so clustering (threshold > 0),
// which only grows pairs[k], only ever turns cells into boundary cells.
// Runs after the merge, in the process that writes the table, whatever
// route built the shards.
#ifndef CTAB_BUILDER_SHARD_THREE_VALUED_H_
#define CTAB_BUILDER_SHARD_THREE_VALUED_H_

#include "builder/config/cell_config.h"
#include "common/format/table_content.h"
#include "common/status.h"

namespace ctab {

// REQUIRES: content built from `config` (same robots, grid and pairs).
// `threads`: OpenMP threads (0 = all).
Status MakeThreeValued(const CellConfig& config, int threads, TableContent* content);

}  // namespace ctab

#endif  // CTAB_BUILDER_SHARD_THREE_VALUED_H_
