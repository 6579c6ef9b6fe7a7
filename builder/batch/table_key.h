// The key of a batch table: a hash of everything that determines the
// table's bytes, and the file name derived from it.
//
// Invariant: two tables with the same key have the same bytes (up to the
// recorded build time, which SOURCE_DATE_EPOCH fixes): the key covers the
// config's meaning (ConfigHash, which includes the cell name), the resolved
// table options (layout, split axes with the layout's default filled in,
// threshold, symmetry), the swept-body options, the table format version,
// whether the table is three-valued, and the builder version. How a table is built (threads, processes,
// shards) is not in it: that never changes the bytes.
#ifndef CTAB_BUILDER_BATCH_TABLE_KEY_H_
#define CTAB_BUILDER_BATCH_TABLE_KEY_H_

#include <cstdint>
#include <string>

#include "builder/shard/build_api.h"
#include "common/model/cell.h"
#include "common/status.h"

namespace ctab {

// "ctab <version>", as the builder records it in every table.
const std::string& BatchBuilderVersion();

// The key; errors: table options that no build accepts (a split of the
// wrong count for the layout).
Result<uint64_t> TableKey(const CellConfig& config, const BuildOptions& options,
                          bool three_valued);

// 16 lower-case hex digits.
std::string KeyText(uint64_t key);

// "<cell>-<key>.ctab": named by the key, so a changed key is a new file and
// an unchanged one is found again.
std::string TableFileName(const std::string& cell, uint64_t key);

}  // namespace ctab

#endif  // CTAB_BUILDER_BATCH_TABLE_KEY_H_
