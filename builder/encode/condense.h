// Stage 4: canonical condensation of a linear quadtree.
//
// The canonical form of a pair's table is the set of maximal quadtree nodes
// all of whose key cells carry the same non-empty payload: whenever all
// 2^child_bits(l) children of a level-(l+1) node are present at level l with
// equal payloads, they are replaced by their parent, recursively up to the
// root (common/morton.h). The form depends only on which cell carries which
// payload, so any cut into blocks or shards, condensed per piece and then
// condensed again over the concatenation, gives the same nodes.
#ifndef CTAB_BUILDER_ENCODE_CONDENSE_H_
#define CTAB_BUILDER_ENCODE_CONDENSE_H_

#include "builder/sample/node_list.h"
#include "builder/sample/pair_space.h"
#include "common/morton.h"

namespace ctab {

// Condenses `nodes` in place. REQUIRES: codes sorted, nodes disjoint and
// aligned to their levels, equal payloads have equal ids (one dict).
// One pass with a stack: O(n) time, no extra memory beyond the output.
void CondenseSorted(const MortonSpace& space, NodeList* nodes);

// The condensed node list of a set of colliding 6D cells in
// the pair's layout: independent of the fast sampler's recursion.
NodeList NodesFromCells(const PairSpace& space, const std::vector<uint64_t>& colliding);

}  // namespace ctab

#endif  // CTAB_BUILDER_ENCODE_CONDENSE_H_
