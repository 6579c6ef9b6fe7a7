// CondenseSorted (builder/encode/condense.h): table-driven cases built from
// explicit cell lists, checked against an independent definition of the
// canonical form (maximal uniform dyadic boxes) computed by brute force.
#include "builder/encode/condense.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/morton.h"

namespace ctab {
namespace {

struct Node {
  uint64_t code;
  int level;
  uint32_t payload;
  bool operator==(const Node&) const = default;
};

// Payload of each key cell (0 = free) -> the canonical node set by brute
// force: a level-l node is emitted iff all its cells carry the same
// non-zero payload and its parent's cells do not all carry it.
std::vector<Node> Canonical(const MortonSpace& s, const std::map<uint64_t, uint32_t>& cells) {
  auto uniform = [&](uint64_t base, int level) -> uint32_t {
    const uint64_t n = uint64_t{1} << s.span_bits(level);
    auto it = cells.find(base);
    if (it == cells.end()) return 0;
    for (uint64_t i = 0; i < n; ++i) {
      auto jt = cells.find(base + i);
      if (jt == cells.end() || jt->second != it->second) return 0;
    }
    return it->second;
  };
  std::vector<Node> out;
  for (const auto& [code, payload] : cells) {
    int best = 0;
    for (int l = 1; l <= s.max_level(); ++l) {
      const uint64_t base = code & ~((uint64_t{1} << s.span_bits(l)) - 1);
      if (uniform(base, l) != payload) break;
      best = l;
    }
    const uint64_t base = code & ~((uint64_t{1} << s.span_bits(best)) - 1);
    Node n{base, best, payload};
    if (out.empty() || !(out.back() == n)) out.push_back(n);
  }
  return out;
}

std::vector<Node> CondenseCells(const MortonSpace& s, const std::vector<Node>& input) {
  NodeList list(1);
  for (const Node& n : input) {
    uint64_t w = n.payload;
    list.Push(n.code, static_cast<uint8_t>(n.level), list.dict.Intern(&w));
  }
  CondenseSorted(s, &list);
  std::vector<Node> out;
  for (size_t k = 0; k < list.size(); ++k) {
    out.push_back({list.codes[k], list.levels[k], static_cast<uint32_t>(*list.dict.Get(list.ids[k]))});
  }
  return out;
}

struct Case {
  std::string name;
  std::vector<int> bits;
  // Cells as (first code, count, payload) runs.
  std::vector<std::array<uint64_t, 3>> runs;
  size_t expected_nodes;  // hand-counted; also compared with Canonical()
};

class CondenseTest : public ::testing::TestWithParam<Case> {};

TEST_P(CondenseTest, MatchesCanonicalForm) {
  const Case& c = GetParam();
  std::array<int, kMaxMortonAxes> bits{};
  for (size_t j = 0; j < c.bits.size(); ++j) bits[j] = c.bits[j];
  const MortonSpace s(static_cast<int>(c.bits.size()), bits);
  std::map<uint64_t, uint32_t> cells;
  std::vector<Node> input;
  for (const auto& r : c.runs) {
    for (uint64_t i = 0; i < r[1]; ++i) {
      cells[r[0] + i] = static_cast<uint32_t>(r[2]);
      input.push_back({r[0] + i, 0, static_cast<uint32_t>(r[2])});
    }
  }
  const std::vector<Node> got = CondenseCells(s, input);
  EXPECT_EQ(got, Canonical(s, cells));
  EXPECT_EQ(got.size(), c.expected_nodes);
  // Condensing an already condensed list changes nothing.
  EXPECT_EQ(CondenseCells(s, got), got);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CondenseTest,
    ::testing::Values(
        // 2D 4x4 (bits 2,2): children of a level-1 node are 4 cells.
        Case{"full_sibling_set_condenses", {2, 2}, {{0, 4, 1}}, 1},
        Case{"partial_sibling_set_stays", {2, 2}, {{0, 3, 1}}, 3},
        Case{"unequal_payloads_stay", {2, 2}, {{0, 2, 1}, {2, 2, 2}}, 4},
        Case{"two_levels_to_root", {2, 2}, {{0, 16, 7}}, 1},
        Case{"three_of_four_quadrants", {2, 2}, {{0, 12, 1}}, 3},
        Case{"misaligned_run", {2, 2}, {{1, 4, 1}}, 4},
        Case{"mixed_payload_quadrants", {2, 2}, {{0, 4, 1}, {4, 4, 2}, {8, 4, 1}, {12, 4, 1}}, 4},
        // 6D 2^6 cells (bits 1 each): 64 siblings.
        Case{"six_d_64_siblings", {1, 1, 1, 1, 1, 1}, {{0, 64, 1}}, 1},
        Case{"six_d_63_siblings", {1, 1, 1, 1, 1, 1}, {{0, 63, 1}}, 63},
        // Unequal axis bits: 3 axes with 2, 1, 0 bits (8 cells): level 0->1
        // groups 4 cells (two axes), level 1->2 groups 2 (one axis).
        Case{"unequal_bits_low_group", {2, 1, 0}, {{0, 4, 1}}, 1},
        Case{"unequal_bits_to_root", {2, 1, 0}, {{0, 8, 1}}, 1},
        Case{"unequal_bits_half_and_pair", {2, 1, 0}, {{0, 4, 1}, {4, 2, 1}}, 3},
        Case{"unequal_bits_6d", {3, 1, 2, 3, 0, 1}, {{0, 512, 3}, {512, 100, 2}, {1000, 24, 2}}, 33}),
    [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

}  // namespace
}  // namespace ctab
