// Helpers shared by the sampler's tests: loading shipped configs at a
// chosen grid, and an independent decoder of TableContent.
//
// The decoder re-implements the normative Morton bit order of
// common/morton.h and the payload conventions of common/format/table_content.h
// from their text, without calling MortonSpace or any builder code, so a
// bug in the production encoding cannot hide itself in the tests.
#ifndef CTAB_TESTS_BUILDER_BUILD_TEST_UTIL_H_
#define CTAB_TESTS_BUILDER_BUILD_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <random>

#include "builder/config/cell_config.h"
#include "common/format/table_content.h"
#include "common/grid.h"

namespace ctab::testing {

// configs/<name>.yaml with its grid replaced (coarser grids keep the
// reachability proof: their cell corners are a subset of the original's).
inline CellConfig LoadConfig(const std::string& name, std::array<uint32_t, 3> grid) {
  Result<CellConfig> c = LoadCellConfig(std::string(CTAB_SOURCE_DIR) + "/configs/" + name + ".yaml");
  EXPECT_TRUE(c.ok()) << c.status().ToString();
  CellConfig config = *c;
  config.grid = grid;
  return config;
}

// A uniformly drawn grid cell index of `config`'s robots.
inline std::array<uint32_t, 3> RandomGridCell(const CellConfig& config, std::mt19937_64& rng) {
  std::array<uint32_t, 3> index;
  for (int k = 0; k < 3; ++k) index[k] = static_cast<uint32_t>(rng() % config.grid[k]);
  return index;
}

// A TCP in the unpadded grid cell `index` of robot r, each coordinate
// snapped to a cell edge (where extremes live) with probability 1/4.
inline Eigen::Vector3d RandomTcpInCell(const RobotConfig& r, const std::array<uint32_t, 3>& grid,
                                       const std::array<uint32_t, 3>& index,
                                       std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) {
    const AxisGrid axis(r.workspace.min[k], r.workspace.max[k], grid[k]);
    const double lo = axis.lower(index[k]), hi = axis.upper(index[k]);
    const int snap = static_cast<int>(rng() % 8);
    p[k] = snap == 0 ? lo : snap == 1 ? hi : lo + (hi - lo) * unit(rng);
  }
  return p;
}

// Small builds (4 per axis keeps a shard file a few kB, so tests can try
// every byte position): one case per layout, one with clustering, one with
// three robots (two pairs). Used by the shard file and merge tests.
struct SmallBuildCase {
  const char* name;
  const char* config;  // configs/<config>.yaml
  Layout layout;
  uint32_t threshold;
};
inline constexpr SmallBuildCase kSmallBuildCases[] = {
    {"two_delta_4d", "two_delta", Layout::k4D, 0},
    {"two_delta_5d", "two_delta", Layout::k5D, 0},
    {"two_delta_6d", "two_delta", Layout::k6D, 0},
    {"two_delta_4d_t3", "two_delta", Layout::k4D, 3},
    {"three_delta_line_4d", "three_delta_line", Layout::k4D, 0},
};

// Independent reading of a PairTable: is 6D cell c6 (full, unfolded grid
// indices) colliding?
class TableDecoder {
 public:
  explicit TableDecoder(const PairTable& t, const std::array<uint32_t, 3>& grid)
      : t_(t), grid_(grid) {
    int split_count = 6 - static_cast<int>(t.layout);
    for (int j = 0; j < 6; ++j) {
      bool split = false;
      for (int i = 0; i < split_count; ++i) split |= t.split[i] == j;
      if (!split) key_axes_.push_back(j);
    }
    for (int j : key_axes_) {
      int b = 0;
      while ((1u << b) < t.axis_cells[j]) ++b;
      bits_.push_back(b);
    }
    max_bits_ = *std::max_element(bits_.begin(), bits_.end());
  }

  bool Colliding(std::array<uint32_t, 6> c6) const {
    if (t_.folded && c6[1] >= grid_[1] / 2) {
      c6[1] = grid_[1] - 1 - c6[1];
      c6[4] = grid_[1] - 1 - c6[4];
    }
    // Code: from the top level down, within a level axis 0 first.
    uint64_t code = 0;
    for (int l = max_bits_ - 1; l >= 0; --l) {
      for (size_t j = 0; j < key_axes_.size(); ++j) {
        if (l < bits_[j]) code = (code << 1) | ((c6[key_axes_[j]] >> l) & 1u);
      }
    }
    auto it = std::upper_bound(t_.codes.begin(), t_.codes.end(), code);
    if (it == t_.codes.begin()) return false;
    const size_t k = (it - t_.codes.begin()) - 1;
    int span = 0;
    for (int b : bits_) span += std::min<int>(t_.levels[k], b);
    if (code - t_.codes[k] >= (uint64_t{1} << span)) return false;
    switch (t_.layout) {
      case Layout::k6D:
        return true;
      case Layout::k5D: {
        const uint32_t v = c6[t_.split[0]];
        for (uint32_t i = t_.interval_offsets[k]; i < t_.interval_offsets[k + 1]; ++i) {
          if (t_.intervals[i].first <= v && v <= t_.intervals[i].last) return true;
        }
        return false;
      }
      case Layout::k4D: {
        const uint64_t w = (uint64_t{t_.slice_rows} * t_.slice_cols + 63) / 64;
        const uint64_t bit = uint64_t{c6[t_.split[0]]} * t_.slice_cols + c6[t_.split[1]];
        const uint64_t word = t_.slice_words[t_.slice_of_node[k] * w + bit / 64];
        return (word >> (bit % 64)) & 1u;
      }
    }
    return false;
  }

 private:
  const PairTable& t_;
  std::array<uint32_t, 3> grid_;
  std::vector<int> key_axes_;
  std::vector<int> bits_;
  int max_bits_ = 0;
};

}  // namespace ctab::testing

#endif  // CTAB_TESTS_BUILDER_BUILD_TEST_UTIL_H_
