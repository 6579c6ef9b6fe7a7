// Stage 5: encodes a pair's condensed node list into its PairTable.
//
//   6D: codes and levels only (every stored node is colliding).
//   5D: each node's payload bit array -> its maximal runs of set bits as
//       CellInterval {first, last}, sorted, disjoint and non-adjacent.
//   4D: the slice store: distinct payloads stored once, slice ids in order
//       of first occurrence in Morton order (deterministic); with threshold
//       t > 0 the slices are clustered (builder/encode/slice_cluster.h) so a
//       representative only ever adds cells to its members. The slices
//       stay bitmaps here; the writer (table_writer.h) stores each one
//       row-coded or as a bitmap by the format's canonical rule, so a
//       clustered representative that is no longer row-convex simply
//       stays a bitmap.
#ifndef CTAB_BUILDER_ENCODE_LAYOUT_ENCODE_H_
#define CTAB_BUILDER_ENCODE_LAYOUT_ENCODE_H_

#include <cstdint>

#include "builder/sample/node_list.h"
#include "builder/sample/pair_space.h"
#include "common/status.h"
#include "common/format/table_content.h"

namespace ctab {

// REQUIRES: `nodes` condensed (condense.h) over space.key, dict words =
// space.payload_words(). Fills every field of *out.
Status EncodePairTable(const PairSpace& space, const NodeList& nodes, uint32_t threshold,
                       PairTable* out);

// The runs of set bits of a bit array of `bits` bits (LSB-first words).
void BitsToIntervals(const uint64_t* words, uint32_t bits, std::vector<CellInterval>* out);

}  // namespace ctab

#endif  // CTAB_BUILDER_ENCODE_LAYOUT_ENCODE_H_
