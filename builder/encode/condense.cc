#include "builder/encode/condense.h"

#include <map>
#include <vector>

#include "builder/sample/brute_force.h"

namespace ctab {

void CondenseSorted(const MortonSpace& space, NodeList* nodes) {
  const size_t n = nodes->size();
  size_t top = 0;  // stack = entries [0, top) of the arrays, rewritten in place
  auto& codes = nodes->codes;
  auto& levels = nodes->levels;
  auto& ids = nodes->ids;
  const int root = space.max_level();
  for (size_t i = 0; i < n; ++i) {
    codes[top] = codes[i];
    levels[top] = levels[i];
    ids[top] = ids[i];
    ++top;
    // Fold complete sibling sets ending at the top into their parent.
    while (true) {
      const int l = levels[top - 1];
      if (l >= root) break;
      const uint64_t k = uint64_t{1} << space.child_bits(l);
      if (top < k) break;
      const int shift = space.span_bits(l);
      const uint64_t parent_mask = (uint64_t{1} << space.span_bits(l + 1)) - 1;
      const uint64_t parent = codes[top - 1] & ~parent_mask;
      if (codes[top - 1] != parent + ((k - 1) << shift)) break;
      const uint32_t id = ids[top - 1];
      bool complete = true;
      for (uint64_t s = 0; s < k && complete; ++s) {
        const size_t e = top - k + s;
        complete = levels[e] == l && ids[e] == id && codes[e] == parent + (s << shift);
      }
      if (!complete) break;
      top -= k;
      codes[top] = parent;
      levels[top] = static_cast<uint8_t>(l + 1);
      ids[top] = id;
      ++top;
    }
  }
  codes.resize(top);
  levels.resize(top);
  ids.resize(top);
}

NodeList NodesFromCells(const PairSpace& space, const std::vector<uint64_t>& colliding) {
  // Group the colliding cells by key cell, setting payload bits.
  const uint32_t words = space.payload_words();
  std::map<uint64_t, std::vector<uint64_t>> by_key;
  for (uint64_t lin : colliding) {
    uint32_t c6[6];
    Unlinear6(space, lin, c6);
    uint32_t key[kMaxMortonAxes];
    for (int j = 0; j < space.key_count; ++j) key[j] = c6[space.key_axes[j]];
    const uint64_t code = space.key.EncodePortable(key);
    auto& w = by_key[code];
    if (w.empty()) w.assign(words, 0);
    uint32_t bit = 0;
    if (space.split_count >= 1) bit = c6[space.split[0]];
    if (space.split_count == 2) bit = bit * space.axis_cells[space.split[1]] + c6[space.split[1]];
    w[bit >> 6] |= uint64_t{1} << (bit & 63);
  }
  NodeList nodes(words);
  for (const auto& [code, w] : by_key) nodes.Push(code, 0, nodes.dict.Intern(w.data()));
  CondenseSorted(space.key, &nodes);
  return nodes;
}

}  // namespace ctab
