// Tests for builder/encode/slice_cluster: the clustering invariant (members
// are subsets of their representative, within t cells), exact added-cell
// counts, determinism, identical candidate sets from both methods, t = 0.
#include "builder/encode/slice_cluster.h"

#include <gtest/gtest.h>

#include <bit>
#include <random>
#include <set>
#include <string>

namespace ctab {
namespace {

uint32_t Count(const uint64_t* w, uint32_t n) {
  uint32_t c = 0;
  for (uint32_t k = 0; k < n; ++k) c += std::popcount(w[k]);
  return c;
}

// Random ortho-convex blobs (ellipses) plus near-copies that differ by a few
// boundary cells, and some sparse noise slices: like real collision slices,
// many are close to each other, a few are far from everything.
SliceSet MakeSlices(uint32_t rows, uint32_t cols, uint32_t base_count, uint32_t copies,
                    uint32_t seed) {
  std::mt19937 rng(seed);
  SliceSet s;
  s.rows = rows;
  s.cols = cols;
  const uint32_t w = s.words_per_slice();
  std::set<std::vector<uint64_t>> seen;
  auto add = [&](const std::vector<uint64_t>& v) {
    if (!seen.insert(v).second) return;  // the caller dedupes at t = 0
    s.words.insert(s.words.end(), v.begin(), v.end());
    s.uses.push_back(1 + rng() % 5);
  };
  std::uniform_real_distribution<double> u(0, 1);
  for (uint32_t b = 0; b < base_count; ++b) {
    std::vector<uint64_t> v(w, 0);
    const double cr = u(rng) * rows, cc = u(rng) * cols;
    const double ar = 1 + u(rng) * rows / 2, ac = 1 + u(rng) * cols / 2;
    for (uint32_t r = 0; r < rows; ++r) {
      for (uint32_t c = 0; c < cols; ++c) {
        const double dr = (r - cr) / ar, dc = (c - cc) / ac;
        if (dr * dr + dc * dc <= 1) v[(r * cols + c) / 64] |= uint64_t{1} << ((r * cols + c) % 64);
      }
    }
    add(v);
    for (uint32_t k = 0; k < copies; ++k) {
      std::vector<uint64_t> m = v;
      const uint32_t flips = 1 + rng() % 6;
      for (uint32_t f = 0; f < flips; ++f) {
        const uint32_t bit = rng() % (rows * cols);
        m[bit / 64] ^= uint64_t{1} << (bit % 64);
      }
      add(m);
    }
  }
  // Tiny slices: pairs of these share no cell yet may be within t.
  for (uint32_t k = 0; k < base_count; ++k) {
    std::vector<uint64_t> v(w, 0);
    for (uint32_t f = 0; f < 1 + rng() % 3; ++f) {
      const uint32_t bit = rng() % (rows * cols);
      v[bit / 64] |= uint64_t{1} << (bit % 64);
    }
    add(v);
  }
  return s;
}

std::vector<std::pair<uint32_t, uint32_t>> BruteForcePairs(const SliceSet& s, uint32_t t) {
  const uint32_t w = s.words_per_slice();
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (uint32_t i = 0; i < s.size(); ++i) {
    for (uint32_t j = i + 1; j < s.size(); ++j) {
      uint32_t x = 0;
      for (uint32_t k = 0; k < w; ++k) x += std::popcount(s.words[i * w + k] ^ s.words[j * w + k]);
      if (x <= t) out.emplace_back(i, j);
    }
  }
  return out;
}

// Checks the contract of ClusterSlices independently of its implementation.
// Returns "" or the first violation.
std::string CheckClustering(const SliceSet& s, uint32_t t, const SliceClustering& c) {
  const uint32_t w = s.words_per_slice();
  if (c.cluster_of.size() != s.size()) return "cluster_of size";
  if (c.words.size() % w != 0) return "words size";
  const uint32_t k = static_cast<uint32_t>(c.words.size() / w);
  std::vector<std::vector<uint64_t>> unions(k, std::vector<uint64_t>(w, 0));
  uint64_t added = 0;
  for (uint32_t i = 0; i < s.size(); ++i) {
    const uint32_t id = c.cluster_of[i];
    if (id >= k) return "id out of range";
    const uint64_t* m = &s.words[i * w];
    const uint64_t* r = &c.words[id * w];
    for (uint32_t q = 0; q < w; ++q) {
      if ((m[q] & ~r[q]) != 0) return "member " + std::to_string(i) + " not a subset of its rep";
      unions[id][q] |= m[q];
    }
    const uint32_t diff = Count(r, w) - Count(m, w);
    if (diff > t) return "member " + std::to_string(i) + " differs by " + std::to_string(diff);
    added += s.uses[i] * diff;
  }
  for (uint32_t id = 0; id < k; ++id) {
    for (uint32_t q = 0; q < w; ++q) {
      if (unions[id][q] != c.words[id * w + q]) return "rep " + std::to_string(id) + " != OR";
    }
  }
  if (added != c.added_cells)
    return "added_cells " + std::to_string(c.added_cells) + " != " + std::to_string(added);
  return "";
}

struct Case {
  const char* name;
  uint32_t rows, cols, base, copies, seed;
};

const Case kCases[] = {
    {"tiny_4x4", 4, 4, 8, 3, 1},  {"odd_5x7", 5, 7, 20, 4, 2},  {"paper_11x11", 11, 11, 40, 5, 3},
    {"grid16", 16, 16, 60, 6, 4}, {"grid32", 32, 32, 30, 8, 5},
};

class SliceClusterCases : public ::testing::TestWithParam<Case> {};

TEST_P(SliceClusterCases, InvariantHoldsForEveryThresholdAndMethod) {
  const Case& k = GetParam();
  const SliceSet s = MakeSlices(k.rows, k.cols, k.base, k.copies, k.seed);
  for (uint32_t t : {1u, 2u, 5u, 10u, 25u, 50u, 150u}) {
    for (ClusterMethod m :
         {ClusterMethod::kSparse, ClusterMethod::kAllPairs, ClusterMethod::kAuto}) {
      const SliceClustering c = ClusterSlices(s, t, m);
      EXPECT_EQ(CheckClustering(s, t, c), "") << "t=" << t << " method=" << static_cast<int>(m);
    }
  }
}

TEST_P(SliceClusterCases, SparseAndAllPairsCandidatesMatchBruteForce) {
  const Case& k = GetParam();
  const SliceSet s = MakeSlices(k.rows, k.cols, k.base, k.copies, k.seed);
  for (uint32_t t : {1u, 3u, 5u, 10u, 25u, 100u}) {
    const auto ref = BruteForcePairs(s, t);
    EXPECT_EQ(CandidatePairs(s, t, ClusterMethod::kSparse), ref) << "t=" << t;
    EXPECT_EQ(CandidatePairs(s, t, ClusterMethod::kAllPairs), ref) << "t=" << t;
  }
}

TEST_P(SliceClusterCases, DeterministicAndMethodIndependent) {
  const Case& k = GetParam();
  const SliceSet s = MakeSlices(k.rows, k.cols, k.base, k.copies, k.seed);
  for (uint32_t t : {5u, 25u}) {
    const SliceClustering a = ClusterSlices(s, t, ClusterMethod::kSparse);
    const SliceClustering b = ClusterSlices(s, t, ClusterMethod::kAllPairs);
    const SliceClustering c = ClusterSlices(s, t, ClusterMethod::kSparse);
    EXPECT_EQ(a.cluster_of, b.cluster_of);
    EXPECT_EQ(a.words, b.words);
    EXPECT_EQ(a.added_cells, b.added_cells);
    EXPECT_EQ(a.cluster_of, c.cluster_of);
    EXPECT_EQ(a.words, c.words);
  }
}

TEST_P(SliceClusterCases, ThresholdZeroIsIdentity) {
  const Case& k = GetParam();
  const SliceSet s = MakeSlices(k.rows, k.cols, k.base, k.copies, k.seed);
  const SliceClustering c = ClusterSlices(s, 0);
  EXPECT_EQ(c.words, s.words);
  EXPECT_EQ(c.added_cells, 0u);
  for (uint32_t i = 0; i < s.size(); ++i) EXPECT_EQ(c.cluster_of[i], i);
}

TEST_P(SliceClusterCases, LargerThresholdMergesSomething) {
  // The near-copies are within 12 cells of each other (<= 6 flips each), so
  // t = 25 must merge a good share; if it merged nothing the greedy pass
  // would be broken (or the candidates empty).
  const Case& k = GetParam();
  const SliceSet s = MakeSlices(k.rows, k.cols, k.base, k.copies, k.seed);
  const SliceClustering c = ClusterSlices(s, 25);
  EXPECT_LT(c.words.size(), s.words.size() * 3 / 4);
  EXPECT_GT(c.added_cells, 0u);
}

INSTANTIATE_TEST_SUITE_P(All, SliceClusterCases, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

// Greedy union growth: B, C and D are each within t = 2 of the seed A, but
// after A + B + C the union has 12 cells and adding D would make it 13, three
// more than A. Only an exact check on the union (not pairwise distances to
// the seed) rejects D.
TEST(SliceCluster, RejectsMemberThatWouldBreakTheInvariantOfAnother) {
  SliceSet s;
  s.rows = 1;
  s.cols = 16;
  const uint64_t a = 0x3FF;     // cells 0..9
  const uint64_t base = 0x1FF;  // cells 0..8
  s.words = {a, base | (1u << 10), base | (1u << 11), base | (1u << 12)};
  s.uses = {1, 1, 1, 1};
  for (ClusterMethod m : {ClusterMethod::kSparse, ClusterMethod::kAllPairs}) {
    const SliceClustering c = ClusterSlices(s, 2, m);
    EXPECT_EQ(CheckClustering(s, 2, c), "");
    EXPECT_EQ(c.cluster_of[1], c.cluster_of[0]);
    EXPECT_EQ(c.cluster_of[2], c.cluster_of[0]);
    EXPECT_NE(c.cluster_of[3], c.cluster_of[0]);
    EXPECT_EQ(c.added_cells, 2u + 2u + 2u);  // A, B, C each 2 short of 0..11
  }
}

// The checker itself must catch a broken clustering (negative test).
TEST(SliceCluster, CheckerCatchesLostCellsAndWrongCounts) {
  const SliceSet s = MakeSlices(8, 8, 10, 3, 7);
  SliceClustering c = ClusterSlices(s, 10);
  ASSERT_EQ(CheckClustering(s, 10, c), "");
  SliceClustering lost = c;
  // Drop one set bit from some representative: a member loses a cell.
  for (uint64_t& w : lost.words) {
    if (w != 0) {
      w &= w - 1;
      break;
    }
  }
  EXPECT_NE(CheckClustering(s, 10, lost), "");
  SliceClustering count = c;
  count.added_cells += 1;
  EXPECT_NE(CheckClustering(s, 10, count), "");
  // A clustering that merges everything into one OR violates t on these inputs.
  SliceClustering all;
  all.cluster_of.assign(s.size(), 0);
  all.words.assign(s.words_per_slice(), 0);
  for (uint32_t i = 0; i < s.size(); ++i) all.words[0] |= s.words[i];
  EXPECT_NE(CheckClustering(s, 10, all), "");
}

TEST(SliceCluster, EmptyAndSingleInputs) {
  SliceSet s;
  s.rows = 3;
  s.cols = 3;
  EXPECT_TRUE(ClusterSlices(s, 5).cluster_of.empty());
  s.words = {0x1F};
  s.uses = {4};
  const SliceClustering c = ClusterSlices(s, 5);
  EXPECT_EQ(c.cluster_of, std::vector<uint32_t>{0});
  EXPECT_EQ(c.words, s.words);
}

}  // namespace
}  // namespace ctab
