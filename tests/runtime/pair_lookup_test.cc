// The query engine's building blocks against their references: the spread
// tables give MortonSpace's code (portable and BMI2 encoders), the
// branch-free search gives std::upper_bound's answer.
#include "runtime/src/pair_lookup.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "common/format/table_writer.h"
#include "runtime/src/table.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab::testing {
namespace {

TEST(PairLookupTest, SpreadTablesEqualMortonEncodersAndSearchEqualsUpperBound) {
  SyntheticTable s = MakeSyntheticTable(3, {16, 8, 4},
                                        {{0, 1, Layout::k6D, {2, 5}, true, true},
                                         {0, 2, Layout::k5D, {4, 0}, false, true},
                                         {1, 2, Layout::k4D, {0, 5}, true, false}},
                                        8, 6, 500);
  const std::string bytes = *SerializeTable(s.content);
  std::unique_ptr<rt::Table> t;
  std::string detail;
  ASSERT_EQ(rt::Table::OpenMemory(bytes.data(), bytes.size(), &t, &detail), 0) << detail;
  SplitMix rng(2);
  for (const rt::PairView& p : t->view().pairs) {
    for (int i = 0; i < 20000; ++i) {
      uint32_t c[6], key[6] = {};
      for (int j = 0; j < 6; ++j) c[j] = rng.Below(p.axis_cells[j]);
      for (int k = 0; k < p.space.axes(); ++k) key[k] = c[p.key_axes[k]];
      const uint64_t code = rt::KeyCode(p, c);
      ASSERT_EQ(code, p.space.EncodePortable(key));
      if (MortonSpace::HasBmi2()) {
        ASSERT_EQ(code, p.space.EncodeBmi2(key));
      }
      // Any code in the key space, not only those of cells: the search.
      const uint64_t q = rng.Next() & ((uint64_t{1} << p.space.total_bits()) - 1);
      const int64_t want = (std::upper_bound(p.codes, p.codes + p.n, q) - p.codes) - 1;
      ASSERT_EQ(rt::LastNodeAtOrBefore(p, q), want);
    }
    // The extremes of the key space.
    ASSERT_EQ(rt::LastNodeAtOrBefore(p, 0), p.codes[0] == 0 ? 0 : -1);
    ASSERT_EQ(rt::LastNodeAtOrBefore(p, (uint64_t{1} << p.space.total_bits()) - 1),
              static_cast<int64_t>(p.n) - 1);
  }
}

}  // namespace
}  // namespace ctab::testing
