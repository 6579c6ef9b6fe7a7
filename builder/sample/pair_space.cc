#include "builder/sample/pair_space.h"

#include <string>

namespace ctab {

Result<std::vector<int>> ResolveSplitAxes(Layout layout, const std::vector<int>& requested) {
  const int want = 6 - LayoutDims(layout);
  if (requested.empty()) {
    if (layout == Layout::k5D) return std::vector<int>{5};
    if (layout == Layout::k4D) return std::vector<int>{2, 5};
    return std::vector<int>{};
  }
  if (static_cast<int>(requested.size()) != want) {
    return Status::InvalidArgument("split: layout " + std::to_string(LayoutDims(layout)) +
                                   "d splits off " + std::to_string(want) + " axes, got " +
                                   std::to_string(requested.size()));
  }
  for (size_t i = 0; i < requested.size(); ++i) {
    if (requested[i] < 0 || requested[i] > 5) {
      return Status::InvalidArgument("split: axis " + std::to_string(requested[i]) +
                                     " is not in 0..5");
    }
    for (size_t j = 0; j < i; ++j) {
      if (requested[j] == requested[i]) {
        return Status::InvalidArgument("split: axis " + std::to_string(requested[i]) +
                                       " given twice");
      }
    }
  }
  return requested;
}

PairSpace MakePairSpace(uint32_t robot_a, uint32_t robot_b, Layout layout,
                        const std::vector<int>& split, bool folded,
                        const std::array<uint32_t, 3>& grid) {
  PairSpace s;
  s.robot_a = robot_a;
  s.robot_b = robot_b;
  s.layout = layout;
  s.split_count = static_cast<int>(split.size());
  for (int i = 0; i < s.split_count; ++i) s.split[i] = split[i];
  s.folded = folded;
  for (int j = 0; j < 6; ++j) s.axis_cells[j] = grid[j % 3];
  if (folded) s.axis_cells[1] = grid[1] / 2;
  s.key_count = 0;
  std::array<int, kMaxMortonAxes> bits{};
  for (int j = 0; j < 6; ++j) {
    bool is_split = false;
    for (int i = 0; i < s.split_count; ++i) is_split |= s.split[i] == j;
    if (is_split) continue;
    bits[s.key_count] = Log2Exact(s.axis_cells[j]);
    s.key_axes[s.key_count++] = j;
  }
  s.key = MortonSpace(s.key_count, bits);
  return s;
}

}  // namespace ctab
