// Synthetic tables for runtime tests: a brute-force colliding-set predicate
// over a small grid (random integer blobs plus noise, deterministic from a
// seed) and an independent, deliberately simple encoder into TableContent
// for every layout and fold. The encoder shares nothing with the builder's
// condensation code: its own bit interleaving (written from the bit order in
// common/morton.h), its own bottom-up condensation, its own slice store.
#ifndef CTAB_TESTS_RUNTIME_SYNTHETIC_TABLE_H_
#define CTAB_TESTS_RUNTIME_SYNTHETIC_TABLE_H_

#include <array>
#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "common/grid.h"
#include "common/format/table_content.h"
#include "runtime/src/table.h"

namespace ctab::testing {

// splitmix64: deterministic on every platform (std distributions are not).
class SplitMix {
 public:
  explicit SplitMix(uint64_t seed) : s_(seed) {}
  uint64_t Next() {
    uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  uint32_t Below(uint32_t n) { return static_cast<uint32_t>(Next() % n); }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  uint64_t s_;
};

// The truth of one pair: which of the full (unfolded) 6D cells collide.
class PairTruth {
 public:
  // Random blobs (axis-weighted L1 balls, integer arithmetic) and `noise`
  // isolated cells. If `symmetric`, the truth is made invariant under the
  // y reflection (a.y, b.y) -> (n-1-a.y, n-1-b.y), as the fold assumes.
  PairTruth(std::array<uint32_t, 3> grid, uint64_t seed, int blobs, int noise, bool symmetric);

  const std::array<uint32_t, 6>& cells() const { return n_; }
  uint64_t Index(const uint32_t* c) const;
  bool At(const uint32_t* c) const { return bits_[Index(c)]; }
  uint64_t size() const { return bits_.size(); }
  uint64_t count() const;
  void Set(const uint32_t* c, bool v) { bits_[Index(c)] = v; }

 private:
  std::array<uint32_t, 6> n_{};
  std::vector<bool> bits_;
};

// A change to the truth before encoding, to get 4D slices of each kind of
// the version 2 slice store (schemas/table_format.md): in every slice the
// mark touches, row 0 (split[0] cell 0) gets the cells 0 and 2 of split[1]
// set and cell 1 cleared, so that row is two runs and the slice must stay
// a bitmap. Touches no split[0] cell but 0, so it keeps a y-symmetric truth
// symmetric as long as split[0] is not y. REQUIRES: >= 4 cells on split[1].
enum class SliceMark : uint8_t {
  kNone,     // the truth as generated (golden files: frozen)
  kCombAll,  // every key cell's slice
  kCombHalf, // the slices of key cells with a.x < grid[0] / 2 (split axes not a.x)
};

struct PairSpec {
  uint32_t robot_a = 0, robot_b = 1;
  Layout layout = Layout::k6D;
  std::array<uint8_t, 2> split{2, 5};
  bool folded = false;
  bool condense = true;  // false: every key cell is its own level-0 node
  SliceMark mark = SliceMark::kNone;
};

// Encodes `truth` as the pair table `spec` asks for.
PairTable EncodePair(const PairTruth& truth, const std::array<uint32_t, 3>& grid,
                     const PairSpec& spec);

// A complete table: robots r0, r1, ... with workspaces [-0.5 - 0.1 r, 0.5 + 0.2 r]
// style boxes (distinct per robot and axis), one PairTruth per spec.
struct SyntheticTable {
  TableContent content;
  std::vector<PairTruth> truths;  // per pair
};
SyntheticTable MakeSyntheticTable(int robots, std::array<uint32_t, 3> grid,
                                  const std::vector<PairSpec>& pairs, uint64_t seed,
                                  int blobs = 4, int noise = 6);

// The reference answer for robot TCPs `tcp` (3 per robot, inside): the
// pair mask of the truths at AxisGrid::CellOf cells.
uint64_t ReferenceMask(const SyntheticTable& t, const double* tcp);

// A TCP inside cell j of axis g at fraction u in [0, 1] of the cell.
double PointInCell(const AxisGrid& g, uint32_t j, double u);

AxisGrid GridOf(const TableContent& c, int robot, int axis);

// A named synthetic table for layout-parameterised tests (query and
// directory tests share the list, so every layout and fold the runtime reads
// is covered by both).
struct SyntheticCase {
  std::string name;
  int robots;
  std::array<uint32_t, 3> grid;
  std::vector<PairSpec> pairs;
  int noise = 6;
  int blobs = 4;
};
void PrintTo(const SyntheticCase& c, std::ostream* os);

// 6D/5D/4D, folded and not, condensed and not, uneven axis bits, uint16
// intervals and slice ids, three robots with mixed layouts; 4D slices all
// row-coded, all bitmaps and mixed, one column (w = 1) and 512 columns
// (row fields straddling words).
std::vector<SyntheticCase> SyntheticCases();

// Case cs built (MakeSyntheticTable, seed 42, the case's blobs and noise),
// serialized and opened with rt::Table::OpenMemory (which copies the
// bytes): rc 0 and t set, or rc the open error and detail its message.
struct OpenedSyntheticCase {
  SyntheticTable s;
  std::unique_ptr<rt::Table> t;
  int rc = 0;
  std::string detail;
};
std::unique_ptr<OpenedSyntheticCase> OpenSyntheticCase(const SyntheticCase& cs);

}  // namespace ctab::testing

#endif  // CTAB_TESTS_RUNTIME_SYNTHETIC_TABLE_H_
