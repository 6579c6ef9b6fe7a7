#include "tests/runtime/synthetic_table.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <utility>

#include "common/format/table_writer.h"

namespace ctab::testing {

PairTruth::PairTruth(std::array<uint32_t, 3> grid, uint64_t seed, int blobs, int noise,
                     bool symmetric) {
  uint64_t total = 1;
  for (int j = 0; j < 6; ++j) {
    n_[j] = grid[j % 3];
    total *= n_[j];
  }
  bits_.assign(total, false);
  SplitMix rng(seed);
  struct Blob {
    std::array<int64_t, 6> c;
    int64_t r;
  };
  std::vector<Blob> bs;
  for (int b = 0; b < blobs; ++b) {
    Blob bl;
    for (int j = 0; j < 6; ++j) bl.c[j] = rng.Below(n_[j]);
    bl.r = 500 + rng.Below(900);  // in units where every axis spans 1024
    bs.push_back(bl);
  }
  uint32_t c[6];
  for (uint64_t i = 0; i < total; ++i) {
    uint64_t rest = i;
    for (int j = 5; j >= 0; --j) {
      c[j] = static_cast<uint32_t>(rest % n_[j]);
      rest /= n_[j];
    }
    bool hit = false;
    for (const Blob& bl : bs) {
      int64_t d = 0;
      for (int j = 0; j < 6; ++j) d += std::llabs(int64_t{c[j]} - bl.c[j]) * (1024 / n_[j]);
      if (d <= bl.r) {
        hit = true;
        break;
      }
    }
    bits_[i] = hit;
  }
  for (int k = 0; k < noise; ++k) {
    for (int j = 0; j < 6; ++j) c[j] = rng.Below(n_[j]);
    bits_[Index(c)] = true;
  }
  if (symmetric) {
    for (uint64_t i = 0; i < total; ++i) {
      uint64_t rest = i;
      for (int j = 5; j >= 0; --j) {
        c[j] = static_cast<uint32_t>(rest % n_[j]);
        rest /= n_[j];
      }
      c[1] = n_[1] - 1 - c[1];
      c[4] = n_[4] - 1 - c[4];
      if (bits_[i]) bits_[Index(c)] = true;
    }
  }
}

uint64_t PairTruth::Index(const uint32_t* c) const {
  uint64_t i = 0;
  for (int j = 0; j < 6; ++j) i = i * n_[j] + c[j];
  return i;
}

uint64_t PairTruth::count() const {
  return static_cast<uint64_t>(std::count(bits_.begin(), bits_.end(), true));
}

namespace {

int Log2(uint32_t n) {
  int l = 0;
  while ((1u << l) < n) ++l;
  return l;
}

struct Node {
  uint64_t code;
  int level;
  int payload;  // interned payload id (6D: 0)
};

}  // namespace

PairTable EncodePair(const PairTruth& truth, const std::array<uint32_t, 3>& grid,
                     const PairSpec& spec) {
  PairTable p;
  p.robot_a = spec.robot_a;
  p.robot_b = spec.robot_b;
  p.layout = spec.layout;
  p.split = spec.split;
  p.folded = spec.folded;
  for (int j = 0; j < 6; ++j) p.axis_cells[j] = grid[j % 3];
  if (spec.folded) p.axis_cells[1] /= 2;
  const int dims = LayoutDims(spec.layout);
  const int s0 = dims <= 5 ? spec.split[0] : -1, s1 = dims == 4 ? spec.split[1] : -1;
  std::vector<int> key_axes;
  for (int j = 0; j < 6; ++j) {
    if (j != s0 && j != s1) key_axes.push_back(j);
  }
  std::vector<int> bits;
  int max_bits = 0;
  for (int a : key_axes) {
    bits.push_back(Log2(p.axis_cells[a]));
    max_bits = std::max(max_bits, bits.back());
  }
  auto span = [&](int l) {
    int s = 0;
    for (int b : bits) s += std::min(l, b);
    return s;
  };
  // Interleave as common/morton.h documents it, bit by bit.
  auto encode = [&](const uint32_t* c) {
    uint64_t code = 0;
    for (int l = max_bits - 1; l >= 0; --l) {
      for (size_t i = 0; i < key_axes.size(); ++i) {
        if (l < bits[i]) code = (code << 1) | ((c[key_axes[i]] >> l) & 1u);
      }
    }
    return code;
  };

  std::map<std::vector<uint64_t>, int> interned;  // payload -> id (first appearance order)
  std::vector<std::vector<uint64_t>> payloads;
  auto intern = [&](std::vector<uint64_t> v) {
    auto it = interned.find(v);
    if (it != interned.end()) return it->second;
    int id = static_cast<int>(payloads.size());
    interned.emplace(v, id);
    payloads.push_back(std::move(v));
    return id;
  };

  std::vector<Node> nodes;
  uint64_t key_total = 1;
  for (int a : key_axes) key_total *= p.axis_cells[a];
  const uint32_t rows = s0 >= 0 ? p.axis_cells[s0] : 1, cols = s1 >= 0 ? p.axis_cells[s1] : 1;
  for (uint64_t i = 0; i < key_total; ++i) {
    uint32_t c[6] = {0, 0, 0, 0, 0, 0};
    uint64_t rest = i;
    for (int k = static_cast<int>(key_axes.size()) - 1; k >= 0; --k) {
      c[key_axes[k]] = static_cast<uint32_t>(rest % p.axis_cells[key_axes[k]]);
      rest /= p.axis_cells[key_axes[k]];
    }
    if (dims == 6) {
      if (truth.At(c)) {
        nodes.push_back({encode(c), 0, 0});
        ++p.colliding_cells;
      }
    } else if (dims == 5) {
      std::vector<uint64_t> iv;  // first, last, first, last, ...
      int64_t start = -1;
      for (uint32_t v = 0; v <= rows; ++v) {
        bool on = false;
        if (v < rows) {
          c[s0] = v;
          on = truth.At(c);
          p.colliding_cells += on;
        }
        if (on && start < 0) start = v;
        if (!on && start >= 0) {
          iv.push_back(static_cast<uint64_t>(start));
          iv.push_back(v - 1);
          start = -1;
        }
      }
      c[s0] = 0;
      if (!iv.empty()) nodes.push_back({encode(c), 0, intern(iv)});
    } else {
      std::vector<uint64_t> words((uint64_t{rows} * cols + 63) / 64, 0);
      bool any = false;
      for (uint32_t r = 0; r < rows; ++r) {
        for (uint32_t q = 0; q < cols; ++q) {
          c[s0] = r;
          c[s1] = q;
          if (truth.At(c)) {
            const uint64_t b = uint64_t{r} * cols + q;
            words[b / 64] |= uint64_t{1} << (b % 64);
            any = true;
            ++p.colliding_cells;
          }
        }
      }
      c[s0] = c[s1] = 0;
      if (any) nodes.push_back({encode(c), 0, intern(words)});
    }
  }
  std::sort(nodes.begin(), nodes.end(), [](const Node& a, const Node& b) { return a.code < b.code; });
  if (spec.condense) {
    for (int l = 0; l < max_bits; ++l) {
      const int up = span(l + 1);
      const size_t needed = size_t{1} << (up - span(l));
      std::vector<Node> next;
      size_t i = 0;
      while (i < nodes.size()) {
        const uint64_t parent = nodes[i].code >> up;
        size_t j = i;
        bool uniform = true;
        while (j < nodes.size() && (nodes[j].code >> up) == parent) {
          uniform = uniform && nodes[j].level == l && nodes[j].payload == nodes[i].payload;
          ++j;
        }
        if (uniform && j - i == needed) {
          next.push_back({parent << up, l + 1, nodes[i].payload});
        } else {
          next.insert(next.end(), nodes.begin() + i, nodes.begin() + j);
        }
        i = j;
      }
      nodes = std::move(next);
    }
  }
  for (const Node& n : nodes) {
    p.codes.push_back(n.code);
    p.levels.push_back(static_cast<uint8_t>(n.level));
  }
  if (dims == 5) {
    p.interval_offsets.push_back(0);
    for (const Node& n : nodes) {
      const auto& iv = payloads[n.payload];
      for (size_t k = 0; k < iv.size(); k += 2) {
        p.intervals.push_back({static_cast<uint16_t>(iv[k]), static_cast<uint16_t>(iv[k + 1])});
      }
      p.interval_offsets.push_back(static_cast<uint32_t>(p.intervals.size()));
    }
  }
  if (dims == 4) {
    p.slice_rows = rows;
    p.slice_cols = cols;
    for (const auto& w : payloads) p.slice_words.insert(p.slice_words.end(), w.begin(), w.end());
    for (const Node& n : nodes) p.slice_of_node.push_back(static_cast<uint32_t>(n.payload));
  }
  return p;
}

namespace {

void ApplyMark(const PairSpec& spec, const std::array<uint32_t, 3>& grid, PairTruth* truth) {
  if (spec.mark == SliceMark::kNone) return;
  const int s0 = spec.split[0], s1 = spec.split[1];
  const std::array<uint32_t, 6>& n = truth->cells();
  uint32_t c[6] = {};
  while (true) {
    const bool touched = spec.mark == SliceMark::kCombAll || c[0] < grid[0] / 2;
    if (touched && c[s0] == 0 && c[s1] <= 2) truth->Set(c, c[s1] != 1);
    int j = 0;
    for (; j < 6; ++j) {
      if (++c[j] < n[j]) break;
      c[j] = 0;
    }
    if (j == 6) return;
  }
}

}  // namespace

SyntheticTable MakeSyntheticTable(int robots, std::array<uint32_t, 3> grid,
                                  const std::vector<PairSpec>& pairs, uint64_t seed, int blobs,
                                  int noise) {
  SyntheticTable t;
  TableContent& c = t.content;
  c.cell = "synthetic";
  c.grid = grid;
  c.config_hash = seed * 0x9e3779b97f4a7c15ull + 1;
  c.builder_version = "ctab-test 1";
  c.build_time_unix = 1700000000;
  c.threshold = 0;
  for (int r = 0; r < robots; ++r) {
    RobotInfo ri;
    ri.name = "r";
    ri.name += std::to_string(r);
    // Not dyadic on purpose, so the cell mapping's rounding is exercised.
    ri.workspace_min = {-0.4 - 0.05 * r, -0.3 - 0.02 * r, -0.9};
    ri.workspace_max = {0.4 + 0.03 * r, 0.35, -0.5 + 0.01 * r};
    c.robots.push_back(ri);
  }
  for (size_t k = 0; k < pairs.size(); ++k) {
    t.truths.emplace_back(grid, seed + 1000 * k, blobs, noise, pairs[k].folded);
    ApplyMark(pairs[k], grid, &t.truths.back());
    c.pairs.push_back(EncodePair(t.truths.back(), grid, pairs[k]));
  }
  return t;
}

AxisGrid GridOf(const TableContent& c, int robot, int axis) {
  return AxisGrid(c.robots[robot].workspace_min[axis], c.robots[robot].workspace_max[axis],
                  c.grid[axis]);
}

uint64_t ReferenceMask(const SyntheticTable& t, const double* tcp) {
  uint64_t mask = 0;
  for (size_t k = 0; k < t.content.pairs.size(); ++k) {
    const PairTable& p = t.content.pairs[k];
    uint32_t c[6];
    for (int j = 0; j < 6; ++j) {
      const int r = static_cast<int>(j < 3 ? p.robot_a : p.robot_b);
      c[j] = GridOf(t.content, r, j % 3).CellOf(tcp[3 * r + j % 3]);
    }
    if (t.truths[k].At(c)) mask |= uint64_t{1} << k;
  }
  return mask;
}

double PointInCell(const AxisGrid& g, uint32_t j, double u) {
  double p = g.lower(j) + u * (g.upper(j) - g.lower(j));
  return std::clamp(p, g.min, g.max);
}

void PrintTo(const SyntheticCase& c, std::ostream* os) { *os << c.name; }

std::vector<SyntheticCase> SyntheticCases() {
  const PairSpec k6{0, 1, Layout::k6D, {2, 5}, false, true};
  return {
      {"6d", 2, {8, 4, 8}, {k6}},
      {"6d_uncondensed", 2, {8, 4, 8}, {{0, 1, Layout::k6D, {2, 5}, false, false}}},
      {"6d_folded", 2, {8, 4, 8}, {{0, 1, Layout::k6D, {2, 5}, true, true}}},
      {"6d_uneven_bits", 2, {16, 2, 4}, {k6}},
      {"5d_split_z", 2, {8, 4, 8}, {{0, 1, Layout::k5D, {5, 0}, false, true}}},
      {"5d_split_x", 2, {8, 4, 8}, {{0, 1, Layout::k5D, {0, 0}, false, true}}},
      {"5d_split_ya_folded", 2, {8, 4, 8}, {{0, 1, Layout::k5D, {1, 0}, true, true}}},
      {"5d_folded", 2, {8, 8, 4}, {{0, 1, Layout::k5D, {5, 0}, true, true}}},
      {"5d_u16_intervals", 2, {512, 2, 2}, {{0, 1, Layout::k5D, {0, 0}, false, true}}, 40},
      {"4d_zz", 2, {8, 4, 8}, {{0, 1, Layout::k4D, {2, 5}, false, true}}},
      {"4d_yy_folded", 2, {8, 4, 8}, {{0, 1, Layout::k4D, {1, 4}, true, true}}},
      {"4d_folded_y1cell", 2, {16, 2, 4}, {{0, 1, Layout::k4D, {2, 5}, true, true}}},
      {"4d_u16_slice_ids", 2, {8, 8, 8}, {{0, 1, Layout::k4D, {2, 5}, false, true}}, 3000},
      {"4d_uncondensed", 2, {8, 4, 8}, {{0, 1, Layout::k4D, {5, 2}, false, false}}},
      // Version 2 slice kinds (query_test checks each case has the kinds
      // its name says): one blob and no noise gives convex slices only.
      {"4d_all_row_coded", 2, {8, 4, 8}, {{0, 1, Layout::k4D, {2, 5}, false, true}}, 0, 1},
      {"4d_all_bitmaps",
       2,
       {8, 4, 8},
       {{0, 1, Layout::k4D, {2, 5}, false, true, SliceMark::kCombAll}}},
      {"4d_mixed_kinds_folded",
       2,
       {8, 4, 8},
       {{0, 1, Layout::k4D, {2, 5}, true, true, SliceMark::kCombHalf}}},
      // split1 = a.y folded to one cell: one column, w = 1.
      {"4d_one_column", 2, {8, 2, 8}, {{0, 1, Layout::k4D, {4, 1}, true, true}}},
      // 512 x 512 slices: 18-bit row fields straddle word boundaries.
      {"4d_wide_slices",
       2,
       {512, 2, 2},
       {{0, 1, Layout::k4D, {0, 3}, false, true, SliceMark::kNone}},
       40},
      {"three_robots_mixed",
       3,
       {8, 4, 4},
       {{0, 1, Layout::k6D, {2, 5}, false, true},
        {0, 2, Layout::k5D, {2, 0}, true, true},
        {1, 2, Layout::k4D, {0, 3}, false, true}}},
  };
}

std::unique_ptr<OpenedSyntheticCase> OpenSyntheticCase(const SyntheticCase& cs) {
  auto o = std::make_unique<OpenedSyntheticCase>();
  o->s = MakeSyntheticTable(cs.robots, cs.grid, cs.pairs, 42, cs.blobs, cs.noise);
  const std::string bytes = *SerializeTable(o->s.content);
  o->rc = rt::Table::OpenMemory(bytes.data(), bytes.size(), &o->t, &o->detail);
  return o;
}

}  // namespace ctab::testing
