// Semantic mutations of real and synthetic tables with every checksum
// recomputed (Reseal: section checksums, content hash, header, directory
// and footer checksums), so each lie reaches the reader's structural and
// semantic checks instead of a checksum. A table the reader refuses must
// be refused with a negative code and a message; a table it accepts must
// survive every query path and every path must agree with the reference
// (every_query_path.h): a mutation that makes one path read outside its
// arrays or answer from another cell than the others fails here.
//
// Under the sanitizers, in a build directory of its own (from the source
// root; DDS and MPI are not needed):
//   cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCTAB_WITH_DDS=OFF
//     -DCTAB_WITH_MPI=OFF "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined
//     -fno-sanitize-recover=undefined" "-DCMAKE_C_FLAGS=-fsanitize=address,undefined"
//   cmake --build build-asan --target ctab_runtime_reseal_fuzz_test
//     ctab_runtime_fuzz_reseal_driver
//   ctest --test-dir build-asan -R reseal
// CTAB_RESEAL_FUZZ_ROUNDS (default 1500) sets the random mutations per table.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "common/format/table_writer.h"
#include "ctab/ctab.h"
#include "runtime/src/pair_bitmap.h"
#include "tests/runtime/every_query_path.h"
#include "tests/runtime/golden_tables.h"
#include "tests/runtime/synthetic_table.h"
#include "tests/runtime/table_bytes.h"

namespace ctab::testing {
namespace {

namespace fmt = format;

// Every golden table (three-valued ones included: an accepted mutant is
// held to the colliding sets and the exact model of its own MODEL
// section), every synthetic case, and a three-robot table of three 6D
// pairs (a pair record copied onto another is then a duplicate the rest of
// the reader cannot tell from a real pair). Names only: the
// test registration reads them before main, the bytes are built lazily.
constexpr const char* kThree6D = "three_6d_pairs";

std::vector<std::string> TableNames() {
  std::vector<std::string> out = GoldenTableNames();
  for (const std::string& name : ThreeValuedGoldenTableNames()) out.push_back(name);
  for (const SyntheticCase& cs : SyntheticCases()) out.push_back(cs.name);
  out.push_back(kThree6D);
  return out;
}

std::string TableBytes(const std::string& name) {
  std::vector<std::string> goldens = GoldenTableNames();
  for (const std::string& g : ThreeValuedGoldenTableNames()) goldens.push_back(g);
  for (const std::string& golden : goldens) {
    if (golden != name) continue;
    std::ifstream in(GoldenTablePath(name), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  for (const SyntheticCase& cs : SyntheticCases()) {
    if (cs.name != name) continue;
    SyntheticTable t = MakeSyntheticTable(cs.robots, cs.grid, cs.pairs, 42, cs.blobs, cs.noise);
    return *SerializeTable(t.content);
  }
  const PairSpec k6{0, 1, Layout::k6D, {2, 5}, false, true};
  PairSpec k6b = k6, k6c = k6;
  k6b.robot_b = 2;
  k6c.robot_a = 1;
  k6c.robot_b = 2;
  SyntheticTable t = MakeSyntheticTable(3, {8, 4, 4}, {k6, k6b, k6c}, 7);
  return *SerializeTable(t.content);
}

// Where the fields a mutation edits lie in one table's bytes.
struct Fields {
  size_t meta = 0, meta_size = 0;
  uint32_t robots = 0, pairs = 0;
  size_t Robot(uint32_t r) const { return meta + fmt::kMetaFixedSize + fmt::kRobotRecordSize * r; }
  size_t Pair(uint32_t k) const {
    return meta + fmt::kMetaFixedSize + fmt::kRobotRecordSize * robots + fmt::kPairRecordSize * k;
  }
  std::vector<RawSection> sections;
};

Fields FieldsOf(const std::string& b) {
  Fields f;
  f.sections = RawSections(b);
  const RawSection* meta = FindSection(f.sections, fmt::kSecMeta, fmt::kGlobalSection);
  f.meta = meta->offset;
  f.meta_size = meta->size;
  f.robots = LoadU32(b.data() + f.meta);
  f.pairs = LoadU32(b.data() + f.meta + 4);
  return f;
}

// The open contract, then every path when it opened. Both bitmap budgets:
// the default (bitmaps, summaries, kernels) and 0 (every pair on its
// directory: the directory kernel and pipeline). Returns the open code.
int OpenAndQueryEveryPath(const std::string& b, uint64_t seed, std::string* problem) {
  int first_rc = 0;
  for (uint64_t budget : {rt::kBitmapBudgetBytes, uint64_t{0}}) {
    std::unique_ptr<rt::Table> t;
    std::string detail;
    const int rc =
        rt::Table::OpenMemoryWithBitmapBudget(b.data(), b.size(), budget, &t, &detail);
    if (budget == rt::kBitmapBudgetBytes) first_rc = rc;
    if (rc != 0) {
      if (rc > 0 || t != nullptr || detail.empty()) *problem = "refused without a reason";
      if (rc != first_rc) *problem = "the bitmap budget changed the verdict";
      return rc;
    }
    const std::string p = CheckEveryQueryPath(t.get(), seed);
    if (!p.empty()) {
      *problem = (budget == 0 ? "directories: " : "bitmaps: ") + p;
      return rc;
    }
  }
  // The C API on the same bytes (the handle's copy of the kernel).
  ctab_table* h = nullptr;
  if (ctab_open_memory(b.data(), b.size(), &h) != 0) {
    *problem = "ctab_open_memory refused what Table opened";
    return first_rc;
  }
  std::vector<double> tcp(3 * static_cast<size_t>(ctab_robot_count(h)), 0.0);
  uint64_t m;
  const int r = ctab_query(h, tcp.data(), &m);
  if (r != CTAB_FREE && r != CTAB_COLLISION && r != CTAB_E_OUTSIDE) *problem = "ctab_query at 0";
  ctab_close(h);
  return first_rc;
}

// The values a mutation writes into a double: the attacker's workspaces,
// subnormals, extremes, and small moves of the value it replaces.
double DoubleFor(SplitMix* rng, double old, double other) {
  const double specials[] = {0.0,      -0.0,     5e-324,   -5e-324, 1e-320,  -1e-310,
                             1e-300,   -1e-300,  1.7e308,  -1.7e308, DBL_MAX, -DBL_MAX,
                             1e308,    -1e308,   1e7,      -1e7,     1e-9,    1.0,
                             -1.0,     2.5,      std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()};
  switch (rng->Below(6)) {
    case 0: return specials[rng->Below(sizeof specials / sizeof specials[0])];
    case 1: return other;
    case 2: return std::nextafter(other, rng->Below(2) ? DBL_MAX : -DBL_MAX);
    case 3: return std::ldexp(old, static_cast<int>(rng->Below(80)) - 40);
    case 4: return -old;
    default: return old + (rng->Uniform() - 0.5) * 0.2;
  }
}

uint64_t IntegerFor(SplitMix* rng, uint64_t old, int bytes) {
  const uint64_t specials[] = {0, 1, 2, 3, 4, 7, 8, 15, 16, 31, 32, 63, 64, 255, 256, 1023, 1024,
                               1025, 65535, 65536, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF,
                               0xFFFFFFFE, uint64_t{1} << 40, ~uint64_t{0}};
  uint64_t v;
  switch (rng->Below(5)) {
    case 0: v = specials[rng->Below(sizeof specials / sizeof specials[0])]; break;
    case 1: v = old + 1; break;
    case 2: v = old - 1; break;
    case 3: v = old ^ (uint64_t{1} << rng->Below(8 * bytes)); break;
    default: v = rng->Next(); break;
  }
  return bytes == 8 ? v : v & ((uint64_t{1} << (8 * bytes)) - 1);
}

void Store(std::string* b, size_t at, uint64_t v, int bytes) {
  if (at + bytes > b->size()) return;
  for (int i = 0; i < bytes; ++i) (*b)[at + i] = static_cast<char>(v >> (8 * i));
}
uint64_t Load(const std::string& b, size_t at, int bytes) {
  uint64_t v = 0;
  if (at + bytes > b.size()) return 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t{static_cast<uint8_t>(b[at + i])} << (8 * i);
  return v;
}

// One semantic edit: a field of META (workspace, grid, names, pair
// record), a record copied onto another, an element of a section, a
// directory entry, the header's features or version, the footer.
void Mutate(std::string* b, const Fields& f, SplitMix* rng) {
  const uint32_t robots = f.robots, pairs = f.pairs;
  switch (rng->Below(10)) {
    case 0:
    case 1: {  // a workspace bound
      const uint32_t r = rng->Below(robots), i = rng->Below(3), hi = rng->Below(2);
      const size_t at = f.Robot(r) + 8 * i + 24 * hi, other = f.Robot(r) + 8 * i + 24 * (1 - hi);
      double old, oth;
      const uint64_t ob = Load(*b, at, 8), tb = Load(*b, other, 8);
      std::memcpy(&old, &ob, 8);
      std::memcpy(&oth, &tb, 8);
      const double v = DoubleFor(rng, old, oth);
      uint64_t bits;
      std::memcpy(&bits, &v, 8);
      Store(b, at, bits, 8);
      if (rng->Below(3) == 0) {  // the whole box moved together
        const double w = -v;
        std::memcpy(&bits, &w, 8);
        Store(b, other, bits, 8);
      }
      break;
    }
    case 2: {  // a fixed META field: counts, grid, threshold, string refs
      static const int kAt[] = {0, 4, 8, 12, 16, 20, 32, 36, 40, 44};
      const size_t at = f.meta + kAt[rng->Below(10)];
      Store(b, at, IntegerFor(rng, Load(*b, at, 4), 4), 4);
      break;
    }
    case 3: {  // a robot's name reference or bytes
      const size_t rec = f.Robot(rng->Below(robots));
      const uint32_t off = static_cast<uint32_t>(Load(*b, rec + 48, 4));
      switch (rng->Below(3)) {
        case 0: Store(b, rec + 52, IntegerFor(rng, Load(*b, rec + 52, 4), 4), 4); break;
        case 1: Store(b, rec + 48, IntegerFor(rng, off, 4), 4); break;
        default: Store(b, f.meta + off, rng->Below(2) ? 0 : rng->Below(256), 1); break;
      }
      break;
    }
    case 4: {  // a pair record field
      static const int kAt[] = {0, 4, 8, 9, 10, 11, 12, 13, 14, 16, 20, 24, 28, 32, 36,
                                40, 44, 48, 56, 64, 72, 80, 88};
      const int at = kAt[rng->Below(sizeof kAt / sizeof kAt[0])];
      const int bytes = at < 8 || (at >= 16 && at < 48) ? 4 : at < 14 ? 1 : at == 14 ? 2 : 8;
      const size_t p = f.Pair(rng->Below(pairs)) + at;
      Store(b, p, IntegerFor(rng, Load(*b, p, bytes), bytes), bytes);
      break;
    }
    case 5: {  // a record copied onto another (duplicate pair or robot)
      if (rng->Below(2) == 0 && pairs > 1) {
        const uint32_t from = rng->Below(pairs), to = rng->Below(pairs);
        const std::string rec = b->substr(f.Pair(from), fmt::kPairRecordSize);
        if (rng->Below(2)) {
          b->replace(f.Pair(to), fmt::kPairRecordSize, rec);
        } else {
          b->replace(f.Pair(to), 8, rec.substr(0, 8));  // only the robots
        }
      } else {
        const uint32_t from = rng->Below(robots), to = rng->Below(robots);
        b->replace(f.Robot(to), fmt::kRobotRecordSize, b->substr(f.Robot(from), fmt::kRobotRecordSize));
      }
      break;
    }
    case 6:
    case 7: {  // an element of a pair section
      std::vector<const RawSection*> with_bytes;
      for (const RawSection& s : f.sections) {
        if (s.size > 0 && s.kind != fmt::kSecMeta && s.kind != fmt::kSecBuildInfo) {
          with_bytes.push_back(&s);
        }
      }
      if (with_bytes.empty()) break;
      const RawSection& s = *with_bytes[rng->Below(static_cast<uint32_t>(with_bytes.size()))];
      const int width = s.kind == fmt::kSecCodes || s.kind == fmt::kSecSlices ||
                                s.kind == fmt::kSecRowSlices
                            ? 8
                            : s.kind == fmt::kSecIntervalOffsets ? 4 : 1;
      const uint64_t count = s.size / width;
      if (count == 0) break;
      const size_t at = s.offset + width * rng->Below(static_cast<uint32_t>(count));
      if (s.kind == fmt::kSecLevels) {
        Store(b, at, rng->Below(12), 1);
      } else if (s.kind == fmt::kSecCodes && count > 1 && rng->Below(2)) {
        // A neighbour's code, moved a little: overlaps and misorderings.
        const size_t from = s.offset + 8 * rng->Below(static_cast<uint32_t>(count));
        Store(b, at, Load(*b, from, 8) + rng->Below(3) - 1, 8);
      } else {
        Store(b, at, IntegerFor(rng, Load(*b, at, width), width), width);
      }
      break;
    }
    case 8: {  // a directory entry
      const RawSection& s = f.sections[rng->Below(static_cast<uint32_t>(f.sections.size()))];
      static const int kAt[] = {0, 4, 8, 16};
      const int at = kAt[rng->Below(4)];
      const int bytes = at < 8 ? 4 : 8;
      uint64_t v = IntegerFor(rng, Load(*b, s.entry + at, bytes), bytes);
      if (at >= 8 && rng->Below(2)) v = Load(*b, s.entry + at, 8) + (rng->Below(2) ? 64 : -64);
      Store(b, s.entry + at, v, bytes);
      break;
    }
    default: {  // header version and features, footer fields
      const size_t ftr = FooterAt(*b);
      static const int kHdr[] = {8, 16, 24};
      static const int kFtr[] = {0, 8, 24};
      if (rng->Below(2)) {
        const int at = kHdr[rng->Below(3)];
        Store(b, at, IntegerFor(rng, Load(*b, at, at == 8 ? 4 : 8), at == 8 ? 4 : 8), at == 8 ? 4 : 8);
      } else {
        const int at = kFtr[rng->Below(3)];
        Store(b, ftr + at, IntegerFor(rng, Load(*b, ftr + at, at == 8 ? 4 : 8), at == 8 ? 4 : 8),
              at == 8 ? 4 : 8);
      }
      break;
    }
  }
}

int Rounds() {
  const char* env = std::getenv("CTAB_RESEAL_FUZZ_ROUNDS");
  return env != nullptr ? std::atoi(env) : 1500;
}

class ResealFuzzTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ResealFuzzTest, AcceptedTablesSurviveEveryQueryPath) {
  struct {
    std::string name, bytes;
  } c{GetParam(), TableBytes(GetParam())};
  ASSERT_FALSE(c.bytes.empty()) << c.name;
  std::string problem;
  ASSERT_EQ(OpenAndQueryEveryPath(c.bytes, 1, &problem), 0) << c.name;
  ASSERT_EQ(problem, "") << c.name << " unmutated";
  const Fields f = FieldsOf(c.bytes);
  SplitMix rng(0xc7ab + std::hash<std::string>()(c.name));
  int opened = 0, refused = 0;
  const int rounds = Rounds();
  for (int i = 0; i < rounds; ++i) {
    std::string b = c.bytes;
    const int edits = 1 + rng.Below(3);
    for (int e = 0; e < edits; ++e) Mutate(&b, f, &rng);
    Reseal(&b);
    const int rc = OpenAndQueryEveryPath(b, i, &problem);
    ASSERT_EQ(problem, "") << c.name << " mutation " << i << " (open " << rc << ")";
    (rc == 0 ? opened : refused)++;
  }
  // Both outcomes are exercised: some edits are harmless (a workspace
  // moved a little), most are lies.
  EXPECT_GT(refused, rounds / 4) << c.name;
  RecordProperty("opened", opened);
}

INSTANTIATE_TEST_SUITE_P(Tables, ResealFuzzTest, ::testing::ValuesIn(TableNames()),
                         [](const auto& info) { return info.param; });

// The attacker's findings and the other rules the mapping needs, one by
// one on a real layout: each refused with CTAB_E_CORRUPT and a message
// naming it, and the same table with a harmless workspace change opens.
struct Named {
  const char* name;
  std::function<void(std::string*, const Fields&)> edit;
  int expect;
  const char* message;  // part of the reason
};

void SetF64(std::string* b, size_t at, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  Store(b, at, bits, 8);
}

std::vector<Named> NamedCases() {
  auto ws = [](double lo, double hi) {
    return [lo, hi](std::string* b, const Fields& f) {
      SetF64(b, f.Robot(0) + 0, lo);
      SetF64(b, f.Robot(0) + 24, hi);
    };
  };
  return {
      {"subnormal_workspace", ws(-5e-324, 5e-324), CTAB_E_CORRUPT, "cell scale"},
      {"tiny_subnormal_width", ws(0.0, 1e-320), CTAB_E_CORRUPT, "cell scale"},
      {"overflowing_width", ws(-1.7e308, 1.7e308), CTAB_E_CORRUPT, "width"},
      {"far_from_origin", ws(1e9, 1e9 + 1e-3), CTAB_E_CORRUPT, "from the origin"},
      {"infinite_bound", ws(-1.0, std::numeric_limits<double>::infinity()), CTAB_E_CORRUPT,
       "not finite"},
      {"empty_robot_name", [](std::string* b, const Fields& f) { Store(b, f.Robot(1) + 52, 0, 4); },
       CTAB_E_CORRUPT, "robot 1 name is empty"},
      {"empty_cell_name", [](std::string* b, const Fields& f) { Store(b, f.meta + 36, 0, 4); },
       CTAB_E_CORRUPT, "cell name is empty"},
      {"nul_in_robot_name",
       [](std::string* b, const Fields& f) {
         Store(b, f.meta + Load(*b, f.Robot(0) + 48, 4), 0, 1);
       },
       CTAB_E_CORRUPT, "NUL"},
      {"same_robot_names",
       [](std::string* b, const Fields& f) {
         b->replace(f.Robot(1) + 48, 8, b->substr(f.Robot(0) + 48, 8));
       },
       CTAB_E_CORRUPT, "same name"},
      {"pair_listed_twice",
       [](std::string* b, const Fields& f) {
         Store(b, f.Pair(1) + 4, 1, 4);  // pair (0, 2) becomes a second (0, 1)
       },
       CTAB_E_CORRUPT, "same robots"},
      {"workspace_widened_opens", ws(-2.0, 2.0), 0, ""},
      {"workspace_at_origin_opens", ws(0.0, 1e-3), 0, ""},
  };
}

class NamedMutationTest : public ::testing::TestWithParam<Named> {};

TEST_P(NamedMutationTest, RefusedOrAnsweredOnEveryPath) {
  static const std::string good = TableBytes(kThree6D);
  std::string b = good;
  GetParam().edit(&b, FieldsOf(good));
  Reseal(&b);
  std::string problem;
  const int rc = OpenAndQueryEveryPath(b, 3, &problem);
  EXPECT_EQ(problem, "");
  EXPECT_EQ(rc, GetParam().expect);
  if (GetParam().expect != 0) {
    std::unique_ptr<rt::Table> t;
    std::string detail;
    rt::Table::OpenMemory(b.data(), b.size(), &t, &detail);
    EXPECT_NE(detail.find(GetParam().message), std::string::npos) << detail;
  }
}

void PrintTo(const Named& n, std::ostream* os) { *os << n.name; }

INSTANTIATE_TEST_SUITE_P(Named, NamedMutationTest, ::testing::ValuesIn(NamedCases()),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace ctab::testing
