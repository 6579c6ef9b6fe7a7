// The resolved search directory of a pair, built at open (in memory only,
// not part of the file format). Over the top `bits` of the key code, entry
// b describes the key block [b << shift, (b + 1) << shift):
//   - kDirHit | payload: the whole block lies inside one node; payload is
//     what the query needs of that node (6D: 0; 5D: the node index; 4D:
//     where its slice starts, SliceDirPayload in pair_lookup.h: the stream
//     bit of a row-coded slice's row 0, or kDirBitmap | the first word of a
//     bitmap slice), always below kDirSearch;
//   - 0 (4D: slice 0's payload, without kDirHit): no node covers any key of
//     the block (free);
//   - kDirSearch | lo: the block holds node boundaries; lo is the first node
//     whose code is >= the block start (0 when the node count does not fit
//     30 bits: the search then covers the whole array), and the branch-free
//     search of pair_lookup.h finds the node.
// When the directory has one entry per key (bits == the key's total bits,
// every two_delta / two_delta_fine 4D and 5D pair) no entry is a search:
// a lookup is one array access plus the payload check.
//
// Equivalence with the plain search is by construction from the sorted,
// disjoint, verified nodes (BuildPairDirectory) and is tested cell by cell
// for every directory size (tests/runtime/directory_test.cc).
#ifndef CTAB_RUNTIME_SRC_PAIR_DIRECTORY_H_
#define CTAB_RUNTIME_SRC_PAIR_DIRECTORY_H_

#include <cstddef>
#include <cstdint>

#include "runtime/src/table_view.h"

namespace ctab::rt {

inline constexpr uint32_t kDirHit = uint32_t{1} << 31;
inline constexpr uint32_t kDirSearch = uint32_t{1} << 30;
inline constexpr uint32_t kDirPayloadMask = kDirHit - 1;  // hit payload: 31 bits
inline constexpr uint32_t kDirLoMask = kDirSearch - 1;    // search lo: 30 bits

// Memory for the resolved directories of one table, all pairs together:
// 8 MiB = 2^21 four-byte entries. That is one entry per key for every 4D
// and 5D pair of the shipped configs (two_delta_fine 4D: 2^19 keys = 2 MiB)
// and 2^21 blocks of 4-8 keys for a 6D two_delta pair, while a table of 64
// pairs still costs the cell controller (a few hundred MB to spare at most)
// no more than the floor below: about two entries per node, at most 2^21
// per pair, what the directory cost before it was resolved.
inline constexpr size_t kDirectoryBudgetBytes = size_t{8} << 20;
// The floor's cap: 2^21 entries (8 MiB) per pair.
inline constexpr int kDirFloorMaxBits = 21;

// Directory bits for a pair with n nodes and total_bits key bits in a table
// of pair_count pairs: the budget's share (a power of two), but never fewer
// than about two entries per node (capped at kDirFloorMaxBits), never more
// than one entry per key.
int DirectoryBitsFor(uint64_t n, int total_bits, size_t pair_count);

// Builds p->dir, p->dir_shift, p->search_steps and p->dir_free_payload
// with 2^bits entries (and sets p->full_steps, which open sets for every
// pair anyway).
// REQUIRES: p verified (ParseTable's checks passed: codes sorted and
// disjoint, levels, slice ids in range), 0 <= bits <= total key bits.
void BuildPairDirectory(PairView* p, int bits);

// Builds, at DirectoryBitsFor's size, the directory of every pair of t that
// has no resolved bitmap (p.bitmap empty: over the bitmap budget, a bitmap
// allocation that failed, or no nodes: one free entry, as before) and no
// directory yet. A pair with a bitmap gets none: every query
// path reads the bitmap first (CodeCollides, CellCollidesAs, QueryBatch,
// SelectFastQuery), and it would cost up to kDirectoryBudgetBytes of memory
// and its build time for nothing (two_delta_fine 6D: 8 MiB). So every pair
// has a bitmap or a directory. The budget's share stays per pair of the
// table (pair_count = all pairs): a directory built is the one open built
// when every pair got one. A pair without a bitmap also gets its bitmap
// storage released (ReleaseBitmap: bitmap.data() null), whatever a
// `bitmap = {}` left in it (the query paths test bitmap.empty()).
// REQUIRES: t's pairs verified (as BuildPairDirectory); call after the
// bitmaps are built. Throws std::bad_alloc if memory is short (ParseTable
// turns that into CTAB_E_NOMEM: open fails rather than leave a pair with
// neither).
void BuildDirectories(TableView* t);

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_PAIR_DIRECTORY_H_
