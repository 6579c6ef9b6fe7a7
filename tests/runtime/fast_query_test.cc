// The specialized query kernels (runtime/src/fast_query.h) answer exactly
// as the portable path (Table::QueryPortable, the code they replace) and as
// the plain search over the cells of Table::CellsOf: answer code and pair
// mask, on 10^5 random queries per table (uniform over the workspaces grown
// by 10 % per side, so outside answers are asked too) and on boundary
// queries: every grid line of every axis, 1 ulp below and above it, the
// box edges and 1 ulp beyond, NaN and +-inf, in each axis with the other
// coordinates random. Tables: every golden table (or those named in
// CTAB_FAST_QUERY_TEST_TABLES) and every synthetic case
// (all layouts, folds along every axis the writer folds, split axes on the
// reflected axes, partial directories with search entries). The kernels
// must really be used on a CPU that runs them (else the test proves
// nothing); the portable fallback (as on a CPU without AVX2/BMI2) is
// checked on the same queries, each kernel variant the CPU runs is
// checked alone, and a negative control corrupts a kernel's
// fold or axis mask and requires the comparison to fail.
#include "runtime/src/fast_query.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "common/format/table_writer.h"
#include "common/format/table_format.h"
#include "ctab/ctab.h"
#include "runtime/src/pair_bitmap.h"
#include "runtime/src/pair_directory.h"
#include "runtime/src/pair_lookup.h"
#include "runtime/src/table.h"
#include "tests/runtime/every_query_path.h"
#include "tests/runtime/golden_tables.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab::testing {
namespace {

constexpr int kRandomQueries = 100000;  // 10^5 per table

// What a table must answer: ReferenceAnswerOf (every_query_path.h), the
// cells of the builder's mapping and the plain search, without the exact
// model, so the kernels are held to the not-free cells they read.
int ReferenceAnswer(const rt::Table& t, const double* tcp, uint64_t* mask) {
  return ReferenceAnswerOf(t, tcp, mask);
}

// Random and boundary queries for t (3 doubles per robot each).
std::vector<double> Queries(const rt::Table& t, uint64_t seed) {
  const rt::TableView& v = t.view();
  const size_t d = v.axes.size();
  SplitMix rng(seed);
  std::vector<double> q;
  auto random_query = [&](double grow) {
    for (size_t i = 0; i < d; ++i) {
      const double lo = v.axes[i].min, hi = v.axes[i].max, w = hi - lo;
      q.push_back(lo - grow * w + (1 + 2 * grow) * w * rng.Uniform());
    }
  };
  for (int n = 0; n < kRandomQueries; ++n) random_query(0.1);
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < d; ++i) {
    const AxisGrid& a = v.axes[i];
    std::vector<double> values = {kNaN, kInf, -kInf, std::nextafter(a.min, -kInf),
                                  std::nextafter(a.max, kInf)};
    for (uint32_t j = 0; j <= a.cells; ++j) {
      const double line = j == a.cells ? a.max : a.lower(j);
      values.push_back(line);
      values.push_back(std::nextafter(line, -kInf));
      values.push_back(std::nextafter(line, kInf));
    }
    for (double x : values) {
      for (int rep = 0; rep < 4; ++rep) {
        random_query(0.0);
        q[q.size() - d + i] = x;
      }
    }
  }
  return q;
}

// Queries where fn(ctx, .) differs from the reference (answer or mask);
// also counts the answers of each kind into *seen (index answer + 2).
size_t Mismatches(const rt::Table& t, rt::QueryFn fn, const void* ctx, const std::vector<double>& q,
                  std::array<size_t, 4>* seen = nullptr) {
  const size_t d = t.view().axes.size();
  size_t bad = 0;
  for (size_t k = 0; k + d <= q.size(); k += d) {
    uint64_t want_mask, got_mask = 12345;
    const int want = ReferenceAnswer(t, &q[k], &want_mask);
    const int got = fn(ctx, &q[k], &got_mask);
    bad += got != want || got_mask != want_mask;
    uint64_t ignored;
    bad += fn(ctx, &q[k], nullptr) != want;  // no mask asked
    bad += fn(ctx, nullptr, &ignored) != CTAB_E_INVALID || ignored != 0;
    if (seen != nullptr && want >= -2) ++(*seen)[want + 2];
  }
  return bad;
}

int ViaQuery(const void* t, const double* tcp, uint64_t* pairs) noexcept {
  return static_cast<const rt::Table*>(t)->Query(tcp, pairs);
}
int ViaPortable(const void* t, const double* tcp, uint64_t* pairs) noexcept {
  return static_cast<const rt::Table*>(t)->QueryPortable(tcp, pairs);
}
int ViaC(const void* t, const double* tcp, uint64_t* pairs) noexcept {
  return ctab_query(static_cast<const ctab_table*>(t), tcp, pairs);
}

// Checks one opened table; name for the messages.
void CheckTable(rt::Table* t, const ctab_table* c_table, const std::string& name) {
  SCOPED_TRACE(name);
  const rt::TableView& v = t->view();
  const bool two_robot_one_pair = v.robots.size() == 2 && v.pairs.size() == 1 && v.pairs[0].n > 0;
  const bool multi_table = v.robots.size() != 2;
  bool every_pair_bitmap = true;
  for (const rt::PairView& p : v.pairs) every_pair_bitmap &= p.n > 0 && !p.bitmap.empty();
  if (rt::CpuRunsFastQuery() && two_robot_one_pair) {
    // Every shipped layout of a two-robot table gets a kernel: 4D through
    // the directory, 5D/6D through the bitmap (built for these sizes).
    EXPECT_TRUE(t->fast_query());
  }
  if (rt::CpuRunsFastQuery() && multi_table && v.robots.size() <= rt::kFastMultiMaxRobots &&
      every_pair_bitmap) {
    EXPECT_TRUE(t->fast_query()) << "3-4 robots, every pair with a bitmap: the multi-pair kernel";
  }
  const std::vector<double> q = Queries(*t, 7 + name.size());
  std::array<size_t, 4> seen{};
  EXPECT_EQ(Mismatches(*t, &ViaQuery, t, q, &seen), 0u);
  // Every kind of answer was asked (else the comparison is weak).
  EXPECT_GT(seen[0], 0u) << "invalid";
  EXPECT_GT(seen[1], 0u) << "outside";
  EXPECT_GT(seen[2] + seen[3], 0u) << "free or collision";
  EXPECT_EQ(Mismatches(*t, &ViaPortable, t, q), 0u);
  {
    // The batch (FastBatchBitmap on bitmap kernels) against the reference.
    const size_t d = v.axes.size(), n = q.size() / d;
    std::vector<int> results(n);
    std::vector<uint64_t> masks(n);
    ASSERT_EQ(t->QueryBatch(n, q.data(), results.data(), masks.data()), 0);
    size_t bad = 0;
    for (size_t i = 0; i < n; ++i) {
      uint64_t want_mask;
      const int want = ReferenceAnswer(*t, &q[i * d], &want_mask);
      bad += results[i] != want || masks[i] != want_mask;
    }
    EXPECT_EQ(bad, 0u) << "batch";
  }
  if (c_table != nullptr) {
    EXPECT_EQ(Mismatches(*t, &ViaC, c_table, q), 0u);
  }

  // The fallback as on a CPU without AVX2/BMI2: no kernel selected, and
  // Query through the portable path answers the same.
  rt::FastPair f;
  EXPECT_EQ(rt::SelectFastQuery(v, &f, rt::FastIsa::kNone), nullptr);
  if (t->fast_query()) {
    // Each kernel variant this CPU runs, with a
    // negative control: a kernel whose fold mask lost a bit, or whose mask
    // of axis 0 lost one, must be caught.
    // A bitmap table's kernel with and without the block summary
    // (whichever the table's size picks at open, both are checked); its
    // negative control, a summary that calls every block free, must be
    // caught too.
    const bool bitmap = !v.pairs[0].bitmap.empty();
    rt::FastMulti multi;
    for (rt::FastIsa isa : {rt::FastIsa::kAvx2}) {
      if (static_cast<int>(isa) > static_cast<int>(rt::BestFastIsa())) continue;
      for (rt::FastSummary summary : {rt::FastSummary::kOff, rt::FastSummary::kOn}) {
        SCOPED_TRACE(std::to_string(static_cast<int>(isa)) + " summary " +
                     std::to_string(static_cast<int>(summary)));
        const rt::QueryFn fn = rt::SelectFastQuery(v, &f, isa, summary, &multi);
        ASSERT_NE(fn, nullptr);
        if (multi_table) {
          // The multi-pair kernel (with the pairs' summaries under kOn,
          // without under kOff), and its negative controls: any one pair
          // whose fold or axis-0 mask lost a bit, or whose summary calls
          // every block free, must be caught.
          ASSERT_EQ(f.multi, &multi);
          EXPECT_EQ(f.bitmap, nullptr);
          EXPECT_EQ(Mismatches(*t, fn, &f, q), 0u);
          const std::vector<uint64_t> all_free(1 << 16, 0);  // more than any summary here
          for (int k = 0; k < multi.pairs; ++k) {
            EXPECT_EQ(multi.pair[k].summary != nullptr, summary == rt::FastSummary::kOn);
            if (multi.pair[k].summary != nullptr) {
              ASSERT_LE(v.pairs[k].summary.size(), all_free.size());
              rt::FastMulti lying = multi;
              lying.pair[k].summary = all_free.data();
              rt::FastPair with_lying = f;
              with_lying.multi = &lying;
              EXPECT_GT(Mismatches(*t, fn, &with_lying, q), 0u) << "a lying summary, pair " << k;
            }
            rt::FastMulti broken = multi;
            rt::FastMulti::Pair& pr = broken.pair[k];
            if (pr.fold_xor != 0) {
              pr.fold_xor &= pr.fold_xor - 1;
            } else {
              pr.mask[0] &= pr.mask[0] - 1;
            }
            rt::FastPair with_broken = f;
            with_broken.multi = &broken;
            EXPECT_GT(Mismatches(*t, fn, &with_broken, q), 0u) << "pair " << k;
          }
          continue;
        }
        EXPECT_EQ(f.bitmap != nullptr, bitmap);
        EXPECT_EQ(f.summary != nullptr, bitmap && summary == rt::FastSummary::kOn);
        EXPECT_EQ(Mismatches(*t, fn, &f, q), 0u);
        rt::FastPair broken = f;
        if (v.pairs[0].folded && broken.fold_xor != 0) {
          broken.fold_xor &= broken.fold_xor - 1;  // drops the lowest bit
        } else {
          broken.mask[0] = broken.mask[0] & (broken.mask[0] - 1);
        }
        if (broken.fold_xor != f.fold_xor || broken.mask[0] != f.mask[0]) {
          EXPECT_GT(Mismatches(*t, fn, &broken, q), 0u) << "the comparison cannot fail";
        }
        if (f.summary != nullptr) {
          const std::vector<uint64_t> all_free(v.pairs[0].summary.size(), 0);
          broken = f;
          broken.summary = all_free.data();
          EXPECT_GT(Mismatches(*t, fn, &broken, q), 0u) << "a lying summary must be caught";
        }
      }
    }
    t->UsePortableQueryForTesting();
    EXPECT_FALSE(t->fast_query());
    EXPECT_EQ(Mismatches(*t, &ViaQuery, t, q), 0u);
  }
}

// The golden tables, or the tables in CTAB_FAST_QUERY_TEST_TABLES
// ("a.ctab,b.ctab", e.g. ctab-build outputs of configs/two_delta*.yaml).
TEST(FastQueryTest, GoldenTablesAnswerAsPortableAndSearch) {
  for (const std::string& path : TablesFromEnvOrGolden("CTAB_FAST_QUERY_TEST_TABLES")) {
    const std::string name = path.substr(path.find_last_of('/') + 1);
    std::unique_ptr<rt::Table> t;
    std::string detail;
    ASSERT_EQ(rt::Table::OpenFile(path, &t, &detail), 0) << detail;
    ctab_table* c = nullptr;
    ASSERT_EQ(ctab_open(path.c_str(), &c), 0);
    CheckTable(t.get(), c, name);
    ctab_close(c);
  }
}

class FastQuerySyntheticTest : public ::testing::TestWithParam<SyntheticCase> {};

TEST_P(FastQuerySyntheticTest, AnswersAsPortableAndSearch) {
  const SyntheticCase& cs = GetParam();
  const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(cs);
  ASSERT_EQ(o->rc, 0) << o->detail;
  CheckTable(o->t.get(), nullptr, cs.name);
}

INSTANTIATE_TEST_SUITE_P(Cases, FastQuerySyntheticTest, ::testing::ValuesIn(SyntheticCases()),
                         [](const ::testing::TestParamInfo<SyntheticCase>& i) {
                           return i.param.name;
                         });

// The 4D kernel on partial directories (search entries: blocks holding
// node boundaries): every directory size from 1 entry to one per key, on
// the 4D synthetic cases, against the plain search.
TEST(FastQueryTest, FourDKernelWithSearchEntries) {
  if (!rt::CpuRunsFastQuery()) GTEST_SKIP() << "CPU without AVX2/BMI2: no kernel to test";
  int tested = 0, with_search = 0;
  for (const SyntheticCase& cs : SyntheticCases()) {
    if (cs.robots != 2 || cs.pairs.size() != 1 || cs.pairs[0].layout != Layout::k4D) continue;
    SCOPED_TRACE(cs.name);
    const std::unique_ptr<OpenedSyntheticCase> o = OpenSyntheticCase(cs);
    ASSERT_EQ(o->rc, 0) << o->detail;
    const std::unique_ptr<rt::Table>& t = o->t;
    const rt::PairView& opened = t->view().pairs[0];
    if (opened.n == 0) continue;
    for (int bits = 0; bits <= opened.space.total_bits(); bits += 3) {
      // A view whose pair has a smaller directory (spread pointers stay
      // valid: t outlives it).
      rt::TableView v;
      v.robots = t->view().robots;
      v.axes = t->view().axes;
      v.pairs = {opened};
      // Without its bitmap (these sizes get one at open), so the kernel
      // selected is the directory one.
      rt::ReleaseBitmap(&v.pairs[0]);
      rt::BuildPairDirectory(&v.pairs[0], bits);
      bool search = false;
      for (uint32_t e : v.pairs[0].dir) search |= (e & rt::kDirSearch) != 0;
      with_search += search;
      const std::vector<double> q = Queries(*t, 99 + bits);
      for (rt::FastIsa isa : {rt::FastIsa::kAvx2}) {
        if (static_cast<int>(isa) > static_cast<int>(rt::BestFastIsa())) continue;
        rt::FastPair f;
        const rt::QueryFn fn = rt::SelectFastQuery(v, &f, isa);
        ASSERT_NE(fn, nullptr);
        ASSERT_NE(f.dir, nullptr) << "the directory kernel must be the one tested";
        EXPECT_EQ(Mismatches(*t, fn, &f, q), 0u)
            << "directory bits " << bits << " isa " << static_cast<int>(isa);
        ++tested;
      }
    }
  }
  EXPECT_GT(tested, 10);
  EXPECT_GT(with_search, 0);  // search entries really were exercised
}

}  // namespace
}  // namespace ctab::testing
