#include "runtime/src/pair_directory.h"

#include <algorithm>
#include <bit>
#include <vector>

#include "runtime/src/pair_bitmap.h"
#include "runtime/src/pair_lookup.h"

namespace ctab::rt {

int DirectoryBitsFor(uint64_t n, int total_bits, size_t pair_count) {
  if (n == 0) return 0;  // one empty entry answers every key
  const uint64_t budget_entries = kDirectoryBudgetBytes / sizeof(uint32_t) /
                                  std::max<size_t>(pair_count, 1);
  const int budget_bits = budget_entries == 0 ? 0 : static_cast<int>(std::bit_width(budget_entries)) - 1;
  const int floor_bits = std::min(static_cast<int>(std::bit_width(n)) + 1, kDirFloorMaxBits);
  return std::min(std::max(budget_bits, floor_bits), total_bits);
}

void BuildPairDirectory(PairView* p, int bits) {
  const int total = p->space.total_bits();
  p->dir_shift = total - bits;
  const uint64_t blocks = uint64_t{1} << bits;
  const uint64_t block_last = (uint64_t{1} << p->dir_shift) - 1;  // offset of a block's last key
  const bool lo_fits = p->n <= kDirLoMask;
  p->dir.assign(blocks, 0);
  uint64_t node = 0;      // first node with code >= the block start
  uint64_t max_len = 0;   // nodes starting inside one search block
  // A free 4D entry carries slice 0's payload (never read for the answer,
  // hit is 0) so the branch-free answer reads a valid address.
  const uint32_t free_entry =
      p->dims == 4 && p->n > 0 ? static_cast<uint32_t>(SliceDirPayload(*p, 0)) : 0;
  p->dir_free_payload = free_entry;
  for (uint64_t b = 0; b < blocks; ++b) {
    const uint64_t start = b << p->dir_shift, last = start + block_last;
    while (node < p->n && p->codes[node] < start) ++node;
    uint64_t end = node;  // first node with code > last
    while (end < p->n && p->codes[end] <= last) ++end;
    // The node holding the block's first key, if any: the one before
    // `node` (it starts before the block) or `node` itself (starts at it).
    int64_t cover = -1;
    if (node > 0 && (p->codes[node - 1] | p->span_mask[p->levels[node - 1]]) >= start) {
      cover = static_cast<int64_t>(node) - 1;
    } else if (node < p->n && p->codes[node] == start) {
      cover = static_cast<int64_t>(node);
    }
    uint32_t entry;
    if (cover < 0 && end == node) {
      entry = free_entry;  // no node starts in the block and none reaches into it
    } else if (cover >= 0 &&
               (p->codes[cover] | p->span_mask[p->levels[cover]]) >= last &&
               end - node <= (cover == static_cast<int64_t>(node) ? 1u : 0u)) {
      // One node covers the whole block (so no other node starts in it).
      uint64_t payload = 0;
      if (p->dims == 5) payload = static_cast<uint64_t>(cover);
      if (p->dims == 4) payload = SliceDirPayload(*p, SliceIdOf(*p, static_cast<uint64_t>(cover)));
      // Below kDirSearch: a hit entry must not carry the search bit.
      entry = payload < kDirSearch ? kDirHit | static_cast<uint32_t>(payload) : kDirSearch;
      if (entry == kDirSearch) {
        entry |= lo_fits ? static_cast<uint32_t>(node) : 0;
        max_len = std::max<uint64_t>(max_len, end - node);
      }
    } else {
      entry = kDirSearch | (lo_fits ? static_cast<uint32_t>(node) : 0);
      max_len = std::max<uint64_t>(max_len, end - node);
    }
    p->dir[b] = entry;
  }
  // The search from lo - 1 needs 2^steps > the nodes starting in the block
  // (see LastNodeFrom); a search of the whole array when lo does not fit.
  p->search_steps = lo_fits ? std::bit_width(max_len) : std::bit_width(uint64_t{p->n});
  p->full_steps = std::bit_width(uint64_t{p->n});
}

void BuildDirectories(TableView* t) {
  for (PairView& p : t->pairs) {
    if (!p.bitmap.empty()) continue;
    // No bitmap: release whatever storage a failed or cleared build left
    // (`bitmap = {}` is the initializer-list assignment, which keeps the
    // capacity), so no memory stays behind an empty bitmap (the query
    // paths test empty(), pair_lookup.h CodeCollides, table.cc QueryBatch).
    ReleaseBitmap(&p);
    if (p.dir.empty()) {
      BuildPairDirectory(&p, DirectoryBitsFor(p.n, p.space.total_bits(), t->pairs.size()));
    }
  }
}

}  // namespace ctab::rt
