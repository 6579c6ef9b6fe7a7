// Version 3 golden files (tests/runtime/golden/v3_*.ctab): three-valued
// tables built from shipped configs at small grids. The builder must still
// produce exactly their bytes, and the reader must still open them and give
// the recorded answers (v3_*.answers, the format of golden_test.cc: one
// query per line, 3 numbers per robot, then the expected ctab_query result
// and pair mask). A three-valued table answers a point query exactly, so
// the recorded answers are the exact model's, and the test also holds them
// (and the reader) to ExactChecker: a recorded answer can never hide a
// false negative.
//
// Unlike the v1/v2 files these come from the builder (a three-valued table
// needs a real model: its boundary cells are answered by it), so the test
// lives with the builder's tests. The build time and the builder version
// are fixed, so that neither a clock nor a release changes the bytes. Old
// golden files are never edited: if the build must change its output, add
// new golden files under new names.
//
// To create the files once (refuses to overwrite):
//   CTAB_WRITE_GOLDEN=1 build/tests/builder/shard/three_valued_golden_test
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "builder/shard/three_valued.h"
#include "builder/swept/pair_plan.h"
#include "common/format/table_format.h"
#include "common/format/table_writer.h"
#include "common/model/exact_check.h"
#include "ctab/ctab.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"
#include "common/le_coding.h"
#include "tests/builder/build_test_util.h"
#include "tests/runtime/table_bytes.h"

namespace ctab {
namespace {

struct GoldenV3 {
  std::string name;
  std::string config;  // configs/<config>.yaml
  uint32_t grid;       // cells per robot axis
  Layout layout;
  uint32_t threshold;
  uint64_t seed;  // of the recorded queries
  // A boom tool on every robot: the shipped configs have no tools, and
  // without them no core overlaps, so no cell is proven colliding.
  bool booms;
  // Still what the builder writes. The first four files predate the
  // CELL_BOUNDS section: read (and answered exactly), no longer written.
  bool written = true;
  // The file carries CELL_BOUNDS (the runtime prunes the exact check).
  bool cell_bounds = true;
};

void PrintTo(const GoldenV3& g, std::ostream* os) { *os << g.name; }

std::vector<GoldenV3> Goldens() {
  return {
      // As shipped: one pair, 4D slices, clustering on (it only adds
      // boundary cells); every not-free cell is a boundary cell.
      {"v3_two_delta_4d", "two_delta", 8, Layout::k4D, 5, 301, false, false, false},
      // Free, colliding and boundary cells: one pair (folded by symmetry)
      // in 6D and in 4D, and two pairs in 4D.
      {"v3_two_delta_booms_6d", "two_delta", 4, Layout::k6D, 0, 302, true, false, false},
      {"v3_two_delta_booms_4d", "two_delta", 8, Layout::k4D, 0, 304, true, false, false},
      {"v3_three_delta_line_booms_4d", "three_delta_line", 4, Layout::k4D, 0, 303, true, false,
       false},
      // The same builds with CELL_BOUNDS, as the builder writes them now.
      {"v3_bounds_two_delta_4d", "two_delta", 8, Layout::k4D, 5, 311, false},
      {"v3_bounds_two_delta_booms_6d", "two_delta", 4, Layout::k6D, 0, 312, true},
      {"v3_bounds_two_delta_booms_4d", "two_delta", 8, Layout::k4D, 0, 314, true},
      {"v3_bounds_three_delta_line_booms_4d", "three_delta_line", 4, Layout::k4D, 0, 313, true},
  };
}

constexpr int64_t kGoldenBuildTime = 1700000000;
constexpr const char* kGoldenBuilderVersion = "ctab golden";
constexpr int kQueries = 500;

std::string Dir() { return std::string(CTAB_SOURCE_DIR) + "/tests/runtime/golden/"; }

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CellConfig ConfigOf(const GoldenV3& g) {
  CellConfig config = testing::LoadConfig(g.config, {g.grid, g.grid, g.grid});
  if (g.booms) {
    for (RobotConfig& r : config.robots) r.tools.push_back({{0.0, 0.0, -0.05}, {0.2, 0.12, 0.05}});
  }
  return config;
}

TableContent Build(const GoldenV3& g) {
  const CellConfig config = ConfigOf(g);
  BuildOptions o;
  o.table.layout = g.layout;
  o.table.threshold = g.threshold;
  o.table.symmetry = SymmetryMode::kAuto;
  o.threads = 2;
  Result<TableContent> built = BuildTable(config, o);
  EXPECT_TRUE(built.ok()) << built.status().ToString();
  TableContent content = std::move(built).value();
  EXPECT_TRUE(MakeThreeValued(config, 2, &content).ok());
  content.build_time_unix = kGoldenBuildTime;
  content.builder_version = kGoldenBuilderVersion;
  return content;
}

// Exact pair mask in the table's pair order (the checker's pair list is
// matched by robot indices, as ctab-build verify does).
uint64_t ExactMask(const ExactChecker& checker, const rt::TableView& v, const double* tcp) {
  const ExactAnswer e = checker.Check(tcp);
  uint64_t m = 0;
  for (size_t k = 0; k < v.pairs.size(); ++k) {
    for (size_t j = 0; j < checker.pairs().size(); ++j) {
      if (checker.pairs()[j].a == static_cast<int>(v.pairs[k].robot_a) &&
          checker.pairs()[j].b == static_cast<int>(v.pairs[k].robot_b) &&
          ((e.pair_mask >> j) & 1)) {
        m |= uint64_t{1} << k;
      }
    }
  }
  return m;
}

// Whether some pair of tcp lies in a boundary cell (answered by the model)
// and whether some pair lies in a cell proven colliding.
struct CellStates {
  bool boundary = false, proven = false;
};
CellStates StatesOf(const rt::Table& t, const double* tcp) {
  CellStates out;
  const rt::TableView& v = t.view();
  uint32_t cells[3 * format::kMaxRobots];
  if (t.CellsOf(tcp, cells) != 0) return out;
  for (size_t k = 0; k < v.pairs.size(); ++k) {
    uint32_t c[6];
    for (int i = 0; i < 3; ++i) {
      c[i] = cells[3 * v.pairs[k].robot_a + i];
      c[3 + i] = cells[3 * v.pairs[k].robot_b + i];
    }
    const bool proven = rt::CellCollidesBySearch(v.colliding[k], c);
    out.proven |= proven;
    out.boundary |= !proven && rt::CellCollidesBySearch(v.pairs[k], c);
  }
  return out;
}

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t s) : s_(s) {}
  double Uniform() {
    uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }

 private:
  uint64_t s_;
};

// The recorded queries: half uniform in the workspaces, half bisected
// between an exactly free and an exactly colliding uniform point (near the
// collision surface, where boundary cells are), so the exact model answers
// a good share of them.
std::vector<std::vector<double>> Queries(const GoldenV3& g, const CellConfig& config,
                                         const ExactChecker& checker) {
  SplitMix64 rng(g.seed);
  const size_t n = 3 * config.robots.size();
  auto uniform = [&] {
    std::vector<double> q(n);
    for (size_t r = 0; r < config.robots.size(); ++r) {
      for (int a = 0; a < 3; ++a) {
        const double lo = config.robots[r].workspace.min[a];
        const double hi = config.robots[r].workspace.max[a];
        q[3 * r + a] = lo + (hi - lo) * rng.Uniform();
      }
    }
    return q;
  };
  std::vector<std::vector<double>> out, free_points, hit_points;
  while (out.size() < kQueries / 2) {
    out.push_back(uniform());
    (checker.Check(out.back().data()).pair_mask != 0 ? hit_points : free_points)
        .push_back(out.back());
  }
  for (int tries = 0; hit_points.empty() && tries < 100000; ++tries) {
    std::vector<double> q = uniform();
    if (checker.Check(q.data()).pair_mask != 0) hit_points.push_back(q);
  }
  EXPECT_FALSE(hit_points.empty());
  EXPECT_FALSE(free_points.empty());
  if (hit_points.empty() || free_points.empty()) return out;
  for (size_t i = 0; out.size() < kQueries; ++i) {
    std::vector<double> f = free_points[i % free_points.size()];
    std::vector<double> c = hit_points[(i * 7) % hit_points.size()];
    std::vector<double> mid(n);
    for (int it = 0; it < 40; ++it) {
      for (size_t j = 0; j < n; ++j) mid[j] = 0.5 * (f[j] + c[j]);
      (checker.Check(mid.data()).pair_mask != 0 ? c : f) = mid;
    }
    out.push_back(i % 2 == 0 ? c : f);
  }
  return out;
}

class ThreeValuedGoldenTest : public ::testing::TestWithParam<GoldenV3> {};

TEST_P(ThreeValuedGoldenTest, BuilderStillProducesTheGoldenBytes) {
  const GoldenV3& g = GetParam();
  if (!g.written) GTEST_SKIP() << g.name << ": predates CELL_BOUNDS; read, no longer written";
  const TableContent content = Build(g);
  ASSERT_TRUE(content.three_valued);
  Result<std::string> bytes = SerializeTable(content);
  ASSERT_TRUE(bytes.ok()) << bytes.status().ToString();
  const std::string path = Dir() + g.name + ".ctab";
  if (std::getenv("CTAB_WRITE_GOLDEN") != nullptr) {
    ASSERT_FALSE(std::ifstream(path).good()) << path << " exists; golden files are never rewritten";
    ASSERT_TRUE(WriteFileAtomically(path, *bytes).ok());
    const CellConfig config = ConfigOf(g);
    const ExactChecker checker = MakeExactChecker(config);
    std::unique_ptr<rt::Table> t;
    std::string detail;
    ASSERT_EQ(rt::Table::OpenFile(path, &t, &detail), 0) << detail;
    std::ofstream out(Dir() + g.name + ".answers");
    out.precision(17);
    for (const std::vector<double>& q : Queries(g, config, checker)) {
      for (double v : q) out << v << ' ';
      const uint64_t mask = ExactMask(checker, t->view(), q.data());
      out << (mask ? 1 : 0) << ' ' << mask << '\n';
    }
  }
  const std::string golden = ReadFile(path);
  ASSERT_FALSE(golden.empty()) << "missing " << path;
  EXPECT_EQ(golden.size(), bytes->size());
  EXPECT_TRUE(golden == *bytes) << g.name << ": the builder's bytes changed; a format or build "
                                   "change needs new golden files";
}

TEST_P(ThreeValuedGoldenTest, ReaderStillAnswersFromTheGoldenFileAsTheExactModel) {
  const GoldenV3& g = GetParam();
  const std::string path = Dir() + g.name + ".ctab";
  ctab_table* h = nullptr;
  ASSERT_EQ(ctab_open(path.c_str(), &h), 0) << ctab_last_error_detail();
  struct Closer {
    ctab_table* h;
    ~Closer() { ctab_close(h); }
  } closer{h};
  std::unique_ptr<rt::Table> t;
  std::string detail;
  ASSERT_EQ(rt::Table::OpenFile(path, &t, &detail), 0) << detail;
  EXPECT_EQ(t->view().format_version, 3u);
  ASSERT_TRUE(t->three_valued());
  EXPECT_EQ(t->view().cell_bounds.empty(), !g.cell_bounds);
  const CellConfig config = ConfigOf(g);
  ASSERT_EQ(ctab_robot_count(h), static_cast<int>(config.robots.size()));
  EXPECT_EQ(ctab_config_hash(h), ConfigHash(config));
  const ExactChecker checker = MakeExactChecker(config);

  std::ifstream in(Dir() + g.name + ".answers");
  ASSERT_TRUE(in.good());
  int lines = 0, colliding = 0, boundary = 0, in_proven = 0;
  std::vector<double> tcp(3 * config.robots.size());
  int want;
  uint64_t want_mask;
  while (true) {
    for (double& v : tcp) in >> v;
    in >> want >> want_mask;
    if (!in) break;
    ++lines;
    SCOPED_TRACE("line " + std::to_string(lines));
    // The recorded answer is the exact model's (then the reader's).
    const uint64_t exact = ExactMask(checker, t->view(), tcp.data());
    EXPECT_EQ(want_mask, exact);
    uint64_t mask = 0;
    EXPECT_EQ(ctab_query(h, tcp.data(), &mask), want);
    EXPECT_EQ(mask, want_mask);
    EXPECT_EQ(t->QueryPortable(tcp.data(), &mask), want);
    EXPECT_EQ(mask, want_mask);
    colliding += want;
    const CellStates states = StatesOf(*t, tcp.data());
    boundary += states.boundary;
    in_proven += states.proven;
  }
  EXPECT_EQ(lines, kQueries);
  EXPECT_GT(colliding, 0);
  EXPECT_LT(colliding, lines);
  // The file exercises all three states: some answers came from the model.
  EXPECT_GT(boundary, 0);
  uint64_t proven = 0;
  for (const rt::PairView& c : t->view().colliding) proven += c.colliding_cells;
  if (g.booms) {
    EXPECT_GT(proven, 0u) << g.name << ": no cell proven colliding";
    EXPECT_GT(in_proven, 0) << g.name << ": no answer from a cell proven colliding";
  }
}

// The reader checks CELL_BOUNDS' fixed part and size (each lie resealed,
// so that it reaches the check and not a checksum), while a changed box
// byte is the builder's claim and opens.
TEST(CellBoundsSection, ReaderRefusesAMalformedSection) {
  const std::string golden = ReadFile(Dir() + "v3_bounds_two_delta_booms_4d.ctab");
  ASSERT_FALSE(golden.empty());
  const std::vector<testing::RawSection> sections = testing::RawSections(golden);
  const testing::RawSection* s =
      testing::FindSection(sections, format::kSecCellBounds, format::kGlobalSection);
  ASSERT_NE(s, nullptr);
  struct Lie {
    const char* what;
    uint64_t at;  // offset in the section
    uint32_t value;
    bool refused;
  };
  const Lie lies[] = {
      {"kind", 0, 2, true},
      {"robot count", 4, 3, true},
      {"cells", 8, 4096, true},
      {"reserved", 12, 1, true},
      {"step x (high word: negative)", 44, 0xBFF00000u, true},
      {"a box byte", format::kCellBoundsFixedSize + 3, 7, false},
  };
  for (const Lie& lie : lies) {
    SCOPED_TRACE(lie.what);
    std::string bytes = golden;
    StoreU32At(&bytes, s->offset + lie.at, lie.value);
    testing::Reseal(&bytes);
    std::unique_ptr<rt::Table> t;
    std::string detail;
    const int rc = rt::Table::OpenMemory(bytes.data(), bytes.size(), &t, &detail);
    if (lie.refused) {
      EXPECT_EQ(rc, CTAB_E_CORRUPT) << detail;
      EXPECT_NE(detail.find("CELL_BOUNDS"), std::string::npos) << detail;
    } else {
      EXPECT_EQ(rc, 0) << detail;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Version3, ThreeValuedGoldenTest, ::testing::ValuesIn(Goldens()),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace ctab
