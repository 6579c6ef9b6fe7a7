// BuildTable / ComputeShard / MergeShards (builder/shard/build_api.h):
// every layout marks exactly the brute-force cells at t = 0 (decoded by an
// independent reader), clustering only adds cells, results do not depend on
// threads, shard count or shard order, and bad shard sets are refused.
#include "builder/shard/build_api.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "builder/sample/brute_force.h"
#include "builder/sample/pair_space.h"
#include "builder/sample/robot_cells.h"
#include "common/format/table_writer.h"
#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "tests/builder/build_test_util.h"

namespace ctab {
namespace {

using testing::LoadConfig;
using testing::TableDecoder;

BuildOptions Options(Layout layout, std::vector<int> split = {}, SymmetryMode sym = SymmetryMode::kAuto,
                     uint32_t threshold = 0, int threads = 2) {
  BuildOptions o;
  o.table.layout = layout;
  o.table.split = std::move(split);
  o.table.symmetry = sym;
  o.table.threshold = threshold;
  o.threads = threads;
  return o;
}

TableContent Build(const CellConfig& config, const BuildOptions& o) {
  Result<TableContent> t = BuildTable(config, o);
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  return t.ok() ? *t : TableContent();
}

// Brute-force colliding cells of every pair over the full (unfolded) space.
std::vector<std::set<uint64_t>> Reference(const CellConfig& config, std::vector<RobotPair>* pairs) {
  std::vector<DeltaRobot> robots;
  for (const RobotConfig& r : config.robots) robots.emplace_back(r);
  *pairs = PlanPairs(config, robots);
  std::vector<RobotCells> cells;
  for (const DeltaRobot& r : robots) cells.push_back(RobotCells::Compute(r, config.grid, {}, 2));
  std::vector<std::set<uint64_t>> out;
  for (const RobotPair& p : *pairs) {
    const PairSpace s = MakePairSpace(p.a, p.b, Layout::k6D, {}, false, config.grid);
    const std::vector<uint64_t> v = BruteForceColliding(s, cells[p.a], cells[p.b], 2);
    out.emplace_back(v.begin(), v.end());
  }
  return out;
}

struct LayoutCase {
  std::string name;
  Layout layout;
  std::vector<int> split;
  SymmetryMode symmetry;
};

const std::vector<LayoutCase>& LayoutCases() {
  static const std::vector<LayoutCase> cases = {
      {"6d", Layout::k6D, {}, SymmetryMode::kOff},
      {"6d_sym", Layout::k6D, {}, SymmetryMode::kAuto},
      {"5d", Layout::k5D, {}, SymmetryMode::kOff},
      {"5d_sym", Layout::k5D, {}, SymmetryMode::kAuto},
      {"5d_y", Layout::k5D, {1}, SymmetryMode::kAuto},
      {"4d_zz", Layout::k4D, {}, SymmetryMode::kOff},
      {"4d_zz_sym", Layout::k4D, {}, SymmetryMode::kAuto},
      {"4d_yy_sym", Layout::k4D, {1, 4}, SymmetryMode::kAuto},
      {"4d_yy", Layout::k4D, {1, 4}, SymmetryMode::kOff},
  };
  return cases;
}

struct SmallCell {
  std::string name;
  std::string config;
  std::array<uint32_t, 3> grid;
};

class LayoutsMarkBruteForceCells : public ::testing::TestWithParam<SmallCell> {};

TEST_P(LayoutsMarkBruteForceCells, CellByCell) {
  const CellConfig config = LoadConfig(GetParam().config, GetParam().grid);
  std::vector<RobotPair> pairs;
  const auto reference = Reference(config, &pairs);
  for (const LayoutCase& lc : LayoutCases()) {
    SCOPED_TRACE(lc.name);
    const TableContent t = Build(config, Options(lc.layout, lc.split, lc.symmetry));
    ASSERT_EQ(t.pairs.size(), pairs.size());
    for (size_t p = 0; p < pairs.size(); ++p) {
      const PairTable& pt = t.pairs[p];
      EXPECT_EQ(pt.robot_a, static_cast<uint32_t>(pairs[p].a));
      EXPECT_EQ(pt.robot_b, static_cast<uint32_t>(pairs[p].b));
      if (lc.symmetry == SymmetryMode::kOff) {
        EXPECT_FALSE(pt.folded);
        EXPECT_EQ(pt.colliding_cells, reference[p].size());
      }
      const TableDecoder dec(pt, config.grid);
      const PairSpace full = MakePairSpace(0, 1, Layout::k6D, {}, false, config.grid);
      uint64_t mismatches = 0, total = 1;
      for (int j = 0; j < 6; ++j) total *= full.axis_cells[j];
      for (uint64_t lin = 0; lin < total; ++lin) {
        uint32_t c6[6];
        Unlinear6(full, lin, c6);
        const bool want = reference[p].count(lin) > 0;
        const bool got = dec.Colliding({c6[0], c6[1], c6[2], c6[3], c6[4], c6[5]});
        mismatches += want != got;
      }
      EXPECT_EQ(mismatches, 0u) << "pair " << p;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Cells, LayoutsMarkBruteForceCells,
                         ::testing::Values(SmallCell{"two_delta_8", "two_delta", {8, 8, 8}},
                                           SmallCell{"three_delta_line_4", "three_delta_line", {4, 4, 4}},
                                           SmallCell{"asym_848", "two_delta", {8, 4, 8}}),
                         [](const ::testing::TestParamInfo<SmallCell>& i) { return i.param.name; });

// two_delta as shipped (16 per axis): every layout, with and without
// symmetry, against the unfolded 6D table on a million random cells, plus
// every colliding cell of the 6D table.
TEST(LayoutsAgree, TwoDeltaMillionRandomCells) {
  const CellConfig config = LoadConfig("two_delta", {16, 16, 16});
  const TableContent ref = Build(config, Options(Layout::k6D, {}, SymmetryMode::kOff));
  ASSERT_EQ(ref.pairs.size(), 1u);
  ASSERT_GT(ref.pairs[0].colliding_cells, 0u);
  const TableDecoder ref_dec(ref.pairs[0], config.grid);
  std::mt19937_64 rng(20261214);
  std::vector<std::array<uint32_t, 6>> cells(1000000);
  for (auto& c : cells) {
    for (int j = 0; j < 6; ++j) c[j] = static_cast<uint32_t>(rng() % 16);
  }
  std::vector<char> want(cells.size());
  uint64_t positives = 0;
  for (size_t i = 0; i < cells.size(); ++i) positives += want[i] = ref_dec.Colliding(cells[i]);
  EXPECT_GT(positives, 0u);
  // The variants the small cells do not already cover at this size: each
  // layout once with symmetry, and 4D without (the default layout).
  for (const LayoutCase& lc : LayoutCases()) {
    if (lc.name != "6d_sym" && lc.name != "5d_sym" && lc.name != "4d_zz_sym" &&
        lc.name != "4d_yy_sym" && lc.name != "4d_zz") {
      continue;
    }
    SCOPED_TRACE(lc.name);
    const TableContent t = Build(config, Options(lc.layout, lc.split, lc.symmetry));
    const TableDecoder dec(t.pairs[0], config.grid);
    uint64_t mismatches = 0;
    for (size_t i = 0; i < cells.size(); ++i) mismatches += dec.Colliding(cells[i]) != (want[i] != 0);
    EXPECT_EQ(mismatches, 0u);
    if (lc.symmetry == SymmetryMode::kOff) {
      EXPECT_EQ(t.pairs[0].colliding_cells, ref.pairs[0].colliding_cells);
    }
  }
}

// Clustering may only add cells: every cell colliding at t = 0 stays
// colliding, and the count of added cells is recorded exactly.
TEST(Clustering, OnlyAddsCellsAndCountsThem) {
  const CellConfig config = LoadConfig("two_delta", {8, 8, 8});
  const TableContent exact = Build(config, Options(Layout::k4D, {}, SymmetryMode::kOff, 0));
  const TableDecoder exact_dec(exact.pairs[0], config.grid);
  for (uint32_t t : {5u, 25u}) {
    SCOPED_TRACE("t = " + std::to_string(t));
    const TableContent c = Build(config, Options(Layout::k4D, {}, SymmetryMode::kOff, t));
    ASSERT_EQ(c.pairs.size(), 1u);
    EXPECT_EQ(c.threshold, t);
    const TableDecoder dec(c.pairs[0], config.grid);
    uint64_t lost = 0, added = 0;
    const PairSpace full = MakePairSpace(0, 1, Layout::k6D, {}, false, config.grid);
    for (uint64_t lin = 0; lin < (uint64_t{1} << 18); ++lin) {
      uint32_t c6[6];
      Unlinear6(full, lin, c6);
      const std::array<uint32_t, 6> a{c6[0], c6[1], c6[2], c6[3], c6[4], c6[5]};
      const bool e = exact_dec.Colliding(a), g = dec.Colliding(a);
      lost += e && !g;
      added += g && !e;
    }
    EXPECT_EQ(lost, 0u);
    EXPECT_EQ(added, c.pairs[0].cells_added_by_clustering);
    EXPECT_EQ(c.pairs[0].colliding_cells, exact.pairs[0].colliding_cells + added);
    EXPECT_LE(c.pairs[0].slice_count(), exact.pairs[0].slice_count());
  }
}

std::string Bytes(const TableContent& t) {
  Result<std::string> b = SerializeTable(t);
  EXPECT_TRUE(b.ok()) << b.status().ToString();
  return b.ok() ? *b : std::string();
}

std::vector<std::string> Shards(const CellConfig& config, const BuildOptions& o, uint32_t count) {
  std::vector<std::string> out;
  for (uint32_t k = 0; k < count; ++k) {
    Result<std::string> s = ComputeShard(config, o, {k, count});
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    out.push_back(s.ok() ? *s : std::string());
  }
  return out;
}

std::vector<std::string> Names(size_t n) {
  std::vector<std::string> v;
  for (size_t i = 0; i < n; ++i) {
    std::string name = "s";
    name += std::to_string(i);
    name += ".shard";
    v.push_back(std::move(name));
  }
  return v;
}

struct DeterminismCase {
  std::string name;
  std::string config;
  std::array<uint32_t, 3> grid;
  Layout layout;
  uint32_t threshold;
};

class Deterministic : public ::testing::TestWithParam<DeterminismCase> {};

TEST_P(Deterministic, SameBytesForAnyThreadsShardsAndOrder) {
  const DeterminismCase& c = GetParam();
  const CellConfig config = LoadConfig(c.config, c.grid);
  const std::string one =
      Bytes(Build(config, Options(c.layout, {}, SymmetryMode::kAuto, c.threshold, 1)));
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(Bytes(Build(config, Options(c.layout, {}, SymmetryMode::kAuto, c.threshold, 2))), one);
  std::mt19937 rng(7);
  for (uint32_t count : {1u, 2u, 3u, 7u}) {
    SCOPED_TRACE("shards " + std::to_string(count));
    for (int threads : {1, 2}) {
      if (threads == 1 && count != 3) continue;  // 1 thread x 3 shards covers the mix
      std::vector<std::string> shards =
          Shards(config, Options(c.layout, {}, SymmetryMode::kAuto, c.threshold, threads), count);
      std::shuffle(shards.begin(), shards.end(), rng);  // merge order must not matter
      Result<TableContent> merged = MergeShards(shards, Names(shards.size()));
      ASSERT_TRUE(merged.ok()) << merged.status().ToString();
      EXPECT_EQ(Bytes(*merged), one);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cells, Deterministic,
    ::testing::Values(DeterminismCase{"two_delta_8_6d", "two_delta", {8, 8, 8}, Layout::k6D, 0},
                      DeterminismCase{"two_delta_8_5d", "two_delta", {8, 8, 8}, Layout::k5D, 0},
                      DeterminismCase{"two_delta_8_4d", "two_delta", {8, 8, 8}, Layout::k4D, 0},
                      DeterminismCase{"two_delta_8_4d_t10", "two_delta", {8, 8, 8}, Layout::k4D, 10},
                      DeterminismCase{"three_delta_line_8_4d", "three_delta_line", {8, 8, 8},
                                      Layout::k4D, 0}),
    [](const ::testing::TestParamInfo<DeterminismCase>& i) { return i.param.name; });

class ShardFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = LoadConfig("two_delta", {4, 4, 4});
    shards_ = Shards(config_, Options(Layout::k4D), 3);
  }
  Status Merge(const std::vector<std::string>& files) {
    return MergeShards(files, Names(files.size())).status();
  }
  CellConfig config_;
  std::vector<std::string> shards_;
};

TEST_F(ShardFaults, CompleteSetMerges) { EXPECT_TRUE(Merge(shards_).ok()); }

TEST_F(ShardFaults, MissingShardRefused) {
  const Status s = Merge({shards_[0], shards_[2]});
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("1/3"), std::string::npos) << s.message();
}

TEST_F(ShardFaults, DuplicateShardRefused) {
  const Status s = Merge({shards_[0], shards_[1], shards_[1], shards_[2]});
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("duplicate"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("s2.shard"), std::string::npos) << s.message();
}

TEST_F(ShardFaults, ForeignConfigRefused) {
  CellConfig other = config_;
  other.grid = {8, 4, 4};
  std::vector<std::string> files = shards_;
  files[1] = Shards(other, Options(Layout::k4D), 3)[1];
  const Status s = Merge(files);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("s1.shard"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("config"), std::string::npos) << s.message();
}

TEST_F(ShardFaults, ForeignOptionsRefused) {
  std::vector<std::string> files = shards_;
  files[2] = Shards(config_, Options(Layout::k5D), 3)[2];
  const Status s = Merge(files);
  EXPECT_EQ(s.code(), StatusCode::kMismatch);
  EXPECT_NE(s.message().find("s2.shard"), std::string::npos) << s.message();
}

TEST_F(ShardFaults, OtherShardCountRefused) {
  std::vector<std::string> files = shards_;
  files[2] = Shards(config_, Options(Layout::k4D), 4)[2];
  EXPECT_EQ(Merge(files).code(), StatusCode::kMismatch);
}

TEST_F(ShardFaults, EveryFlippedByteRefused) {
  // Flip each byte of one shard in turn (a stride keeps it fast); the
  // checksum or the parser must refuse every one, naming the file.
  const std::string& good = shards_[1];
  for (size_t i = 0; i < good.size(); i += std::max<size_t>(1, good.size() / 997)) {
    std::vector<std::string> files = shards_;
    files[1][i] = static_cast<char>(files[1][i] ^ 0x5a);
    const Status s = Merge(files);
    ASSERT_FALSE(s.ok()) << "byte " << i;
    EXPECT_NE(s.message().find("s1.shard"), std::string::npos) << s.message();
  }
}

TEST_F(ShardFaults, TruncatedAndEmptyRefused) {
  for (size_t len : {size_t{0}, size_t{7}, size_t{40}, shards_[0].size() - 1}) {
    std::vector<std::string> files = shards_;
    files[0].resize(len);
    const Status s = Merge(files);
    EXPECT_EQ(s.code(), StatusCode::kCorrupt) << len;
  }
  EXPECT_EQ(Merge({}).code(), StatusCode::kInvalidArgument);
}

class CancelAfter : public ProgressSink {
 public:
  explicit CancelAfter(uint64_t limit) : limit_(limit) {}
  void SetTotal(uint64_t units) override { total_ = units; }
  void Add(uint64_t units) override { done_ += units; }
  bool Cancelled() const override { return done_.load() >= limit_; }
  uint64_t total_ = 0;
  std::atomic<uint64_t> done_{0};

 private:
  uint64_t limit_;
};

TEST(Progress, ReportsAllWorkAndCancels) {
  const CellConfig config = LoadConfig("two_delta", {8, 8, 8});
  CancelAfter never(~uint64_t{0});
  ASSERT_TRUE(ComputeShard(config, Options(Layout::k6D), {0, 1}, &never).ok());
  EXPECT_GT(never.total_, 0u);
  EXPECT_EQ(never.done_.load(), never.total_);
  CancelAfter soon(1);
  Result<std::string> r = ComputeShard(config, Options(Layout::k6D), {0, 1}, &soon);
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
}

TEST(Options, BadSplitAndShardRefused) {
  const CellConfig config = LoadConfig("two_delta", {4, 4, 4});
  EXPECT_EQ(ComputeShard(config, Options(Layout::k4D, {2}), {0, 1}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeShard(config, Options(Layout::k4D, {2, 2}), {0, 1}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeShard(config, Options(Layout::k5D, {6}), {0, 1}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ComputeShard(config, Options(Layout::k6D), {3, 3}).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(Header, FilledFromConfig) {
  const CellConfig config = LoadConfig("two_delta", {4, 4, 4});
  const TableContent t = Build(config, Options(Layout::k4D));
  EXPECT_EQ(t.cell, "two_delta");
  ASSERT_EQ(t.robots.size(), 2u);
  EXPECT_EQ(t.robots[1].name, "right");
  EXPECT_EQ(t.robots[1].workspace_max, config.robots[1].workspace.max);
  EXPECT_EQ(t.grid, config.grid);
  EXPECT_EQ(t.config_hash, ConfigHash(config));
  EXPECT_EQ(t.builder_version.rfind("ctab ", 0), 0u);
}

}  // namespace
}  // namespace ctab
