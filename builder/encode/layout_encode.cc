#include "builder/encode/layout_encode.h"

#include <bit>
#include <string>

#include "builder/encode/condense.h"
#include "builder/encode/slice_cluster.h"

namespace ctab {

namespace {

// The same nodes with payload ids re-assigned in order of first occurrence
// (the canonical numbering; drops dictionary entries no node uses).
NodeList Canonical(const NodeList& nodes) {
  NodeList out(nodes.dict.words());
  out.codes = nodes.codes;
  out.levels = nodes.levels;
  out.ids.resize(nodes.size());
  for (size_t k = 0; k < nodes.size(); ++k) out.ids[k] = out.dict.Intern(nodes.dict.Get(nodes.ids[k]));
  return out;
}

uint64_t CollidingCells(const PairSpace& space, const NodeList& nodes) {
  std::vector<uint64_t> popcount(nodes.dict.size());
  for (uint32_t s = 0; s < nodes.dict.size(); ++s) {
    const uint64_t* w = nodes.dict.Get(s);
    for (uint32_t i = 0; i < nodes.dict.words(); ++i) popcount[s] += std::popcount(w[i]);
  }
  uint64_t colliding = 0;
  for (size_t k = 0; k < nodes.size(); ++k) {
    colliding += popcount[nodes.ids[k]] << space.key.span_bits(nodes.levels[k]);
  }
  return colliding;
}

// Clusters the slices (threshold > 0), maps every node to its cluster's
// representative and condenses again: siblings whose slices joined one
// cluster now carry equal payloads.
NodeList Clustered(const PairSpace& space, const NodeList& nodes, uint32_t threshold) {
  SliceSet set;
  set.rows = space.rows();
  set.cols = space.cols();
  set.words = nodes.dict.data();
  set.uses.assign(nodes.dict.size(), 0);
  for (uint32_t id : nodes.ids) ++set.uses[id];
  const SliceClustering c = ClusterSlices(set, threshold);
  NodeList out(nodes.dict.words());
  out.codes = nodes.codes;
  out.levels = nodes.levels;
  const uint32_t clusters = static_cast<uint32_t>(c.words.size() / out.dict.words());
  std::vector<uint32_t> rep(clusters);
  for (uint32_t s = 0; s < clusters; ++s) rep[s] = out.dict.Intern(&c.words[uint64_t{s} * out.dict.words()]);
  out.ids.resize(nodes.size());
  for (size_t k = 0; k < nodes.size(); ++k) out.ids[k] = rep[c.cluster_of[nodes.ids[k]]];
  CondenseSorted(space.key, &out);
  return Canonical(out);
}

}  // namespace

void BitsToIntervals(const uint64_t* words, uint32_t bits, std::vector<CellInterval>* out) {
  uint32_t i = 0;
  auto test = [words](uint32_t b) { return (words[b >> 6] >> (b & 63)) & 1u; };
  while (i < bits) {
    if (!test(i)) {
      ++i;
      continue;
    }
    const uint32_t first = i;
    while (i < bits && test(i)) ++i;
    out->push_back({static_cast<uint16_t>(first), static_cast<uint16_t>(i - 1)});
  }
}

Status EncodePairTable(const PairSpace& space, const NodeList& input, uint32_t threshold,
                       PairTable* out) {
  if (input.dict.words() != space.payload_words()) {
    return Status::Internal("EncodePairTable: payload size does not match the pair's space");
  }
  *out = PairTable();
  out->robot_a = space.robot_a;
  out->robot_b = space.robot_b;
  out->layout = space.layout;
  out->split = {0, 0};
  for (int i = 0; i < space.split_count; ++i) out->split[i] = static_cast<uint8_t>(space.split[i]);
  out->folded = space.folded;
  out->axis_cells = space.axis_cells;

  NodeList nodes = Canonical(input);
  if (space.layout == Layout::k4D && threshold > 0) {
    const uint64_t before = CollidingCells(space, nodes);
    nodes = Clustered(space, nodes, threshold);
    const uint64_t after = CollidingCells(space, nodes);
    if (after < before) return Status::Internal("slice clustering removed colliding cells");
    out->cells_added_by_clustering = after - before;
  }
  out->colliding_cells = CollidingCells(space, nodes);
  out->codes = nodes.codes;
  out->levels = nodes.levels;

  if (space.layout == Layout::k5D) {
    std::vector<CellInterval> per_payload;
    std::vector<uint32_t> begin(nodes.dict.size()), end(nodes.dict.size());
    for (uint32_t s = 0; s < nodes.dict.size(); ++s) {
      begin[s] = static_cast<uint32_t>(per_payload.size());
      BitsToIntervals(nodes.dict.Get(s), space.payload_bits(), &per_payload);
      end[s] = static_cast<uint32_t>(per_payload.size());
    }
    out->interval_offsets.reserve(nodes.size() + 1);
    out->interval_offsets.push_back(0);
    for (size_t k = 0; k < nodes.size(); ++k) {
      const uint32_t s = nodes.ids[k];
      out->intervals.insert(out->intervals.end(), per_payload.begin() + begin[s],
                            per_payload.begin() + end[s]);
      out->interval_offsets.push_back(static_cast<uint32_t>(out->intervals.size()));
    }
  } else if (space.layout == Layout::k4D) {
    out->slice_rows = space.rows();
    out->slice_cols = space.cols();
    out->slice_of_node = nodes.ids;
    out->slice_words = nodes.dict.data();
  }
  return Status::Ok();
}

}  // namespace ctab
