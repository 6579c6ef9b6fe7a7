#include "builder/build/condense.h"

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

}  // namespace ctab
