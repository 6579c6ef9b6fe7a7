// ctab::rt::Table: an open, verified table and its queries. The C API
// (c_api.cc) is a thin shell over this class; the tools use it directly for
// what the C API does not expose (sections, feature words).
//
// Thread safety: after Open returns, every const method may be called from
// any number of threads at once. Queries are noexcept, allocate nothing and
// take no lock.
#ifndef CTAB_RUNTIME_SRC_TABLE_H_
#define CTAB_RUNTIME_SRC_TABLE_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/src/fast_query.h"
#include "runtime/src/file_bytes.h"
#include "runtime/src/motion_coarse.h"
#include "runtime/src/table_view.h"

namespace ctab::rt {

class ExactFallback;
class MotionAdvance;

class Table {
 public:
  ~Table();

  // 0 or a CTAB_E_* code with *detail naming what failed.
  static int OpenFile(const std::string& path, std::unique_ptr<Table>* out, std::string* detail);
  static int OpenMemory(const void* data, size_t size, std::unique_ptr<Table>* out,
                        std::string* detail);
  // OpenMemory with bitmap_budget_bytes for the resolved bitmaps instead of
  // kBitmapBudgetBytes (ParseTable): tests of the pairs open leaves
  // without a bitmap.
  static int OpenMemoryWithBitmapBudget(const void* data, size_t size,
                                        uint64_t bitmap_budget_bytes,
                                        std::unique_ptr<Table>* out, std::string* detail);

  const TableView& view() const { return view_; }
  bool mapped() const { return bytes_.mapped(); }
  int robot_count() const { return static_cast<int>(view_.robots.size()); }
  int pair_count() const { return static_cast<int>(view_.pairs.size()); }

  // ctab_query: CTAB_FREE, CTAB_COLLISION, CTAB_E_OUTSIDE or CTAB_E_INVALID.
  // *pairs (if not null) gets the colliding pair mask (0 on errors). Calls
  // the kernel chosen at open (fast_query.h) or QueryPortable: one indirect
  // call, always to the same target (predicted).
  int Query(const double* tcp, uint64_t* pairs) const noexcept {
    return query_fn_(&fast_, tcp, pairs);
  }
  // What Query calls, for callers that keep their own copy (the C API's
  // handle: a copy of the FastPair next to the function pointer saves the
  // query two dependent loads). Valid while this table lives.
  QueryFn query_fn() const { return query_fn_; }
  const FastPair& fast_pair() const { return fast_; }
  // The same answers through the portable path, whatever kernel Query uses
  // (the reference the kernels are tested against; the fallback on CPUs
  // without AVX2/BMI2).
  int QueryPortable(const double* tcp, uint64_t* pairs) const noexcept;
  // True if Query runs a specialized kernel (fast_query.h) for the pairs'
  // (not-free) cells.
  bool fast_query() const { return inner_fn_ != &PortableNotFreeThunk; }
  // True for a three-valued table: Query answers boundary cells with the
  // exact model (exact_fallback.h).
  bool three_valued() const { return view_.three_valued; }
  // Test hook: makes Query use the portable path (as on a CPU without the
  // kernels' instructions). Not thread-safe: call before sharing the table.
  void UsePortableQueryForTesting();
  // ctab_query_motion (motion.cc). On a three-valued table the boundary
  // cells a motion crosses are decided by conservative advancement with
  // the exact model (motion_advance.h).
  int QueryMotion(const double* from, const double* to, uint64_t* pairs) const noexcept;
  // Test hook: multiplies the motion advancement's speed bounds by scale
  // (a negative control) and, with end_checks false, leaves out its exact
  // checks at the motion's ends (so that only the steps decide).
  // Three-valued tables only; not thread-safe.
  void SetMotionSpeedScaleForTesting(double scale, bool end_checks = true);
  // ctab_query_batch.
  int QueryBatch(size_t n, const double* tcp, int* results, uint64_t* pairs) const noexcept;

  // Maps tcp to per-robot cells: 0, CTAB_E_INVALID (NaN/inf; takes
  // precedence) or CTAB_E_OUTSIDE. cells holds 3 per robot.
  int CellsOf(const double* tcp, uint32_t* cells) const noexcept;

 private:
  Table() = default;
  int Init(std::string* detail, uint64_t bitmap_budget_bytes);
  // Query for tables other than two robots with one pair. REQUIRES: tcp
  // not null, *pairs (if not null) already 0.
  [[gnu::noinline]] int QueryPairs(const double* tcp, uint64_t* pairs) const noexcept;
  // ctab_query_batch on the pairs' not-free cells (the whole answer of a
  // two-valued table).
  int QueryBatchNotFree(size_t n, const double* tcp, int* results, uint64_t* pairs) const noexcept;
  // QueryBatch's pipeline when the single pair has a resolved bitmap.
  // Instantiated per layout (kDims == the pair's dims) so the index carries
  // no layout test per query.
  template <int kDims>
  int QueryBatchBitmap(size_t n, const double* tcp, int* results, uint64_t* pairs) const noexcept;
  // The batch's first stage for one query of single pair p: its folded 6D
  // cell c and 0, or an error code with c set to a valid cell (the answer
  // is then discarded).
  int FoldedPairCell(const PairView& p, const double* q, uint32_t* c) const noexcept;

  static int PortableThunk(const void* table, const double* tcp, uint64_t* pairs) noexcept;
  static int PortableNotFreeThunk(const void* table, const double* tcp, uint64_t* pairs) noexcept;
  // Query of a three-valued table: inner_fn_ on the not-free cells, then
  // ResolveBoundary.
  static int ThreeValuedThunk(const void* table, const double* tcp, uint64_t* pairs) noexcept;
  // The same with the multi-pair kernel (FastMultiNotFree), whose cells
  // the exact check takes instead of mapping the TCPs again.
  static int ThreeValuedMultiThunk(const void* table, const double* tcp, uint64_t* pairs) noexcept;
  // The portable lookup of the pairs' (not-free) cells.
  int QueryPortableNotFree(const double* tcp, uint64_t* pairs) const noexcept;
  // The answer of a three-valued table from the not-free pairs `mask` of a
  // query inside every workspace: a pair whose cell is in its colliding set
  // collides, one in a boundary cell is decided by the exact model.
  int ResolveBoundary(const double* tcp, uint64_t mask, uint64_t* pairs) const noexcept;
  // The same with every robot's cells of tcp already mapped (CellsOf's).
  int ResolveBoundaryAt(const double* tcp, const uint32_t* cells, uint64_t mask,
                        uint64_t* pairs) const noexcept;
  // ResolveBoundary(tcp + i * 6, 1, ...) for every query i < n of a
  // two-robot, one-pair table whose results[i] is CTAB_COLLISION (the
  // not-free answer), into results[i] and pairs[i]: the boundary queries
  // are gathered in groups whose arms the exact model computes side by
  // side (ExactFallback::PairCollisions). Same answers.
  void ResolveBoundaryBatch(size_t n, const double* tcp, int* results,
                            uint64_t* pairs) const noexcept;

  // The query kernel, set by Init; its argument is fast_ (fast_.owner ==
  // this for the portable path). For a three-valued table query_fn_ is
  // ThreeValuedThunk and inner_fn_ the kernel of the not-free cells;
  // otherwise both are the same kernel.
  QueryFn query_fn_ = &PortableThunk;
  QueryFn inner_fn_ = &PortableNotFreeThunk;
  std::unique_ptr<ExactFallback> exact_;  // three-valued tables only
  std::unique_ptr<MotionAdvance> advance_;  // three-valued tables only
  // Per pair, the motion walk's coarse map (motion_coarse.h); a pair whose
  // map is empty is walked cell by cell.
  std::vector<CoarseMap> coarse_;
  FastPair fast_;
  FastMulti multi_;  // the multi-pair kernel's data (fast_.multi points here)
  FileBytes bytes_;
  TableView view_;
  // Two robots and their one pair: the query fast path (set by Init).
  bool two_robots_ = false;
};

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_TABLE_H_
