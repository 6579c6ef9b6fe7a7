// Text names of layouts and split axes (config `table:` and command-line flags).
#include <string>
#include <vector>

#include "builder/config/cell_config.h"

namespace ctab {

Result<Layout> ParseLayout(const std::string& text) {
  if (text == "6d") return Layout::k6D;
  if (text == "5d") return Layout::k5D;
  if (text == "4d") return Layout::k4D;
  return Status::InvalidArgument("layout must be 6d, 5d or 4d, got '" + text + "'");
}

// Axis names of a pair's 6D space (common/format/table_content.h): x y z = robot a
// (0..2), x' y' z' = robot b (3..5). Tokens may be separated by commas and/or
// spaces or written together ("zz'").
Result<std::vector<int>> ParseSplitAxes(const std::string& text) {
  std::vector<int> axes;
  auto bad = [&](const std::string& why) {
    return Status::InvalidArgument("split axes " + why +
                                   " (use names x y z for robot a, x' y' z' for robot b, "
                                   "e.g. \"z,z'\"), got '" +
                                   text + "'");
  };
  size_t i = 0;
  while (i < text.size()) {
    char c = text[i];
    if (c == ',' || c == ' ' || c == '\t') {
      ++i;
      continue;
    }
    if (c < 'x' || c > 'z') return bad("contain an unknown axis");
    int axis = c - 'x';
    ++i;
    if (i < text.size() && text[i] == '\'') {
      axis += 3;
      ++i;
    }
    for (int a : axes)
      if (a == axis) return bad("name an axis twice");
    axes.push_back(axis);
    if (axes.size() > 2) return bad("are at most two");
  }
  if (axes.empty()) return bad("are empty");
  return axes;
}

std::string SplitAxesName(const std::vector<int>& axes) {
  std::string out;
  for (int a : axes) {
    if (a < 0 || a > 5) {
      out += '?';
      continue;
    }
    out += static_cast<char>('x' + a % 3);
    if (a >= 3) out += '\'';
  }
  return out;
}

}  // namespace ctab
