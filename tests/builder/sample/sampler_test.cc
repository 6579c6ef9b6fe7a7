// The fast sampler (culling, streaming condensation) against the brute-force
// reference (every cell, every body pair, SAT): identical colliding cells
// and identical encoded pair tables, for every layout, split choice and
// fold, on small cells.
#include "builder/sample/sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "builder/sample/brute_force.h"
#include "builder/encode/condense.h"
#include "builder/encode/layout_encode.h"
#include "builder/sample/robot_cells.h"
#include "builder/shard/shard_plan.h"
#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "tests/builder/build_test_util.h"

namespace ctab {
namespace {

// The 6D cells (Linear6) a node list marks.
std::vector<uint64_t> CellsOf(const PairSpace& s, const NodeList& nodes) {
  std::vector<uint64_t> out;
  for (size_t k = 0; k < nodes.size(); ++k) {
    const uint64_t n = uint64_t{1} << s.key.span_bits(nodes.levels[k]);
    const uint64_t* w = nodes.dict.Get(nodes.ids[k]);
    for (uint64_t i = 0; i < n; ++i) {
      uint32_t key[kMaxMortonAxes];
      s.key.DecodePortable(nodes.codes[k] + i, key);
      uint32_t c6[6] = {0, 0, 0, 0, 0, 0};
      for (int j = 0; j < s.key_count; ++j) c6[s.key_axes[j]] = key[j];
      for (uint32_t bit = 0; bit < s.payload_bits(); ++bit) {
        if (!((w[bit / 64] >> (bit % 64)) & 1u)) continue;
        if (s.split_count >= 1) c6[s.split[0]] = s.split_count == 2 ? bit / s.cols() : bit;
        if (s.split_count == 2) c6[s.split[1]] = bit % s.cols();
        out.push_back(Linear6(s, c6));
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

void ExpectSameTable(const PairTable& x, const PairTable& y) {
  EXPECT_EQ(x.codes, y.codes);
  EXPECT_EQ(x.levels, y.levels);
  EXPECT_EQ(x.interval_offsets, y.interval_offsets);
  EXPECT_EQ(x.intervals, y.intervals);
  EXPECT_EQ(x.slice_of_node, y.slice_of_node);
  EXPECT_EQ(x.slice_words, y.slice_words);
  EXPECT_EQ(x.colliding_cells, y.colliding_cells);
  EXPECT_EQ(x.axis_cells, y.axis_cells);
}

struct Case {
  std::string name;
  std::string config;
  std::array<uint32_t, 3> grid;
  Layout layout;
  std::vector<int> split;
  bool folded;
  // Tools added to every robot (boxes along the lower arms' reach): 5 make
  // 8 bodies a robot, 64 body pairs, the largest pair mask the sampler
  // narrows (fast_sat.h kMaskPairs); 6 make 81 pairs, where it narrows
  // nothing and must still agree.
  int extra_tools = 0;
  // Only robot 0 gets the tools: body counts differ between the robots (the
  // pair index i * nb + j with na != nb).
  bool tools_on_a_only = false;
};

// `count` tools per robot: small boxes around the plate, and last a boom
// pointing at the other robot below the plate, so that in many cells the
// two booms (the highest body pair index) are the only bodies that meet: a
// sampler that mishandled the last pairs of the mask would miss them.
void AddTools(CellConfig* config, int count, bool first_only = false) {
  for (size_t r = 0; r < (first_only ? 1 : config->robots.size()); ++r) {
    const double toward = r == 0 ? 1.0 : -1.0;  // robot 1 stands at +x of robot 0
    for (int k = 0; k < count; ++k) {
      ToolBox tool;
      if (k + 1 < count) {
        const double angle = 2.0 * 3.14159265358979 * k / count;
        tool.center = {0.1 * std::cos(angle), 0.1 * std::sin(angle), -0.02};
        tool.half_extents = {0.03, 0.03, 0.02};
      } else {
        tool.center = {toward * 0.3, 0.0, -0.1};
        tool.half_extents = {0.25, 0.02, 0.02};
      }
      config->robots[r].tools.push_back(tool);
    }
  }
}

class SamplerVsBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(SamplerVsBruteForce, IdenticalCellsAndTables) {
  const Case& c = GetParam();
  CellConfig config = testing::LoadConfig(c.config, c.grid);
  AddTools(&config, c.extra_tools, c.tools_on_a_only);
  std::vector<DeltaRobot> robots;
  for (const RobotConfig& r : config.robots) robots.emplace_back(r);
  const std::vector<RobotPair> pairs = PlanPairs(config, robots);
  ASSERT_FALSE(pairs.empty());
  std::vector<RobotCells> cells;
  for (const DeltaRobot& r : robots) cells.push_back(RobotCells::Compute(r, config.grid, {}, 2));
  ASSERT_GE(cells[0].body_count(), 3 + c.extra_tools);
  const std::vector<int> split = *ResolveSplitAxes(c.layout, c.split);
  uint64_t total_colliding = 0;
  for (const RobotPair& p : pairs) {
    SCOPED_TRACE("pair " + std::to_string(p.a) + "-" + std::to_string(p.b));
    const PairSpace s = MakePairSpace(p.a, p.b, c.layout, split, c.folded, config.grid);
    const std::vector<uint64_t> brute = BruteForceColliding(s, cells[p.a], cells[p.b], 2);
    total_colliding += brute.size();
    // Every leaf kernel this CPU has (fast_sat_lanes.h), the portable one
    // included: each must give the brute force's cells and tables.
    int kernels_run = 0;
    for (LanesKernel kernel : {LanesKernel::kScalar, LanesKernel::kAvx512, LanesKernel::kAvx2}) {
      if (!LanesKernelSupported(kernel)) continue;
      ++kernels_run;
      SCOPED_TRACE("lanes kernel " + std::to_string(static_cast<int>(kernel)));
      const PairSampler sampler(s, cells[p.a], cells[p.b], kernel);
      NodeList fast(s.payload_words());
      sampler.SampleNode(0, s.key.max_level(), &fast);
      EXPECT_EQ(CellsOf(s, fast), brute);

      // The whole-space recursion is already canonical ...
      NodeList again = fast;
      CondenseSorted(s.key, &again);
      EXPECT_EQ(again.codes, fast.codes);
      // ... and equals the brute-force cells condensed independently.
      const NodeList reference = NodesFromCells(s, brute);
      PairTable t_fast, t_ref;
      ASSERT_TRUE(EncodePairTable(s, fast, 0, &t_fast).ok());
      ASSERT_TRUE(EncodePairTable(s, reference, 0, &t_ref).ok());
      ExpectSameTable(t_fast, t_ref);
      EXPECT_EQ(t_fast.colliding_cells, brute.size());

      // Blocks at every level, concatenated and condensed, give the same.
      for (int level = 0; level <= s.key.max_level(); ++level) {
        NodeList blocks(s.payload_words());
        const uint64_t n = uint64_t{1} << (s.key.total_bits() - s.key.span_bits(level));
        for (uint64_t b = 0; b < n; ++b) {
          NodeList part(s.payload_words());
          sampler.SampleNode(b << s.key.span_bits(level), level, &part);
          blocks.Append(part);
        }
        CondenseSorted(s.key, &blocks);
        PairTable t_blocks;
        ASSERT_TRUE(EncodePairTable(s, blocks, 0, &t_blocks).ok());
        SCOPED_TRACE("block level " + std::to_string(level));
        ExpectSameTable(t_blocks, t_ref);
      }
    }
    EXPECT_GE(kernels_run, 1);
  }
  // The cases are chosen so the pair does collide somewhere: a test on an
  // empty set would prove nothing.
  EXPECT_GT(total_colliding, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Cells, SamplerVsBruteForce,
    ::testing::Values(
        Case{"two_delta_4_6d", "two_delta", {4, 4, 4}, Layout::k6D, {}, false},
        Case{"two_delta_8_6d", "two_delta", {8, 8, 8}, Layout::k6D, {}, false},
        Case{"two_delta_8_6d_folded", "two_delta", {8, 8, 8}, Layout::k6D, {}, true},
        Case{"two_delta_8_5d_z2", "two_delta", {8, 8, 8}, Layout::k5D, {}, false},
        Case{"two_delta_8_5d_x", "two_delta", {8, 8, 8}, Layout::k5D, {0}, false},
        Case{"two_delta_8_4d_zz2", "two_delta", {8, 8, 8}, Layout::k4D, {}, false},
        Case{"two_delta_8_4d_yy2_folded", "two_delta", {8, 8, 8}, Layout::k4D, {1, 4}, true},
        Case{"two_delta_8_4d_y2z2", "two_delta", {8, 8, 8}, Layout::k4D, {4, 5}, false},
        Case{"two_delta_8_4d_xy", "two_delta", {8, 8, 8}, Layout::k4D, {0, 1}, false},
        Case{"two_delta_8_4d_z2x", "two_delta", {8, 8, 8}, Layout::k4D, {5, 0}, false},
        Case{"three_delta_line_4_6d", "three_delta_line", {4, 4, 4}, Layout::k6D, {}, false},
        Case{"three_delta_line_4_5d", "three_delta_line", {4, 4, 4}, Layout::k5D, {}, false},
        Case{"three_delta_line_8_4d", "three_delta_line", {8, 8, 8}, Layout::k4D, {}, false},
        Case{"asym_848_6d", "two_delta", {8, 4, 8}, Layout::k6D, {}, false},
        Case{"asym_848_5d", "two_delta", {8, 4, 8}, Layout::k5D, {}, true},
        Case{"asym_848_4d", "two_delta", {8, 4, 8}, Layout::k4D, {}, false},
        Case{"asym_848_4d_yy2", "two_delta", {8, 4, 8}, Layout::k4D, {1, 4}, false},
        Case{"tools_64_pairs_4d", "two_delta", {8, 8, 8}, Layout::k4D, {}, false, 5},
        Case{"tools_81_pairs_6d", "two_delta", {8, 8, 8}, Layout::k6D, {}, false, 6},
        Case{"tools_a_only_6x3_6d", "two_delta", {8, 8, 8}, Layout::k6D, {}, false, 3, true},
        Case{"tools_a_only_11x3_4d", "two_delta", {8, 8, 8}, Layout::k4D, {}, false, 8, true}),
    [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

TEST(ShardPlan, BlockLevelDependsOnlyOnTheSpace) {
  std::array<int, kMaxMortonAxes> bits{5, 5, 5, 5, 5, 5};
  const MortonSpace six(6, bits);
  // 2^30 cells: level 3 leaves 2^12 = 4096 blocks, level 4 only 64.
  EXPECT_EQ(BlockLevel(six), 3);
  const MortonSpace four(4, bits);  // 2^20: level 2 leaves 2^12
  EXPECT_EQ(BlockLevel(four), 2);
  std::array<int, kMaxMortonAxes> small{2, 2, 2, 2, 0, 0};
  EXPECT_EQ(BlockLevel(MortonSpace(4, small)), 0);  // 256 cells: every cell a block
}

}  // namespace
}  // namespace ctab
