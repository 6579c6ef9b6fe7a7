// The exact model of a three-valued table, for its boundary cells: the
// config the MODEL section describes (verified at open) and the exact
// checker of common/model over the table's pairs, the one implementation
// `ctab-build exact` uses too. Behind a small interface so that Eigen
// stays out of the runtime's other headers (and, compiled with hidden
// visibility, out of libctab's exported symbols).
//
// Thread safety: const methods may be called from any number of threads.
// PairCollides allocates nothing, locks nothing and throws nothing.
#ifndef CTAB_RUNTIME_SRC_EXACT_FALLBACK_H_
#define CTAB_RUNTIME_SRC_EXACT_FALLBACK_H_

#include <cstdint>
#include <memory>
#include <string>

#include "runtime/src/table_view.h"

namespace ctab {
class ExactChecker;
}

namespace ctab::rt {

class ExactFallback {
 public:
  // REQUIRES: view verified and three-valued. Null on allocation failure.
  static std::unique_ptr<ExactFallback> Create(const TableView& view);
  ~ExactFallback();

  // True if pair k collides at the TCPs `tcp` (3 per robot, base frames)
  // in the exact model (docs/cell-model.md Section 4). An unreachable TCP
  // (which a validated config cannot have inside its workspaces) counts as
  // colliding: never `free` where the model cannot say.
  bool PairCollides(int k, const double* tcp) const noexcept;
  // The pairs of `pairs` (bit k: pair k) that collide at `tcp` in the
  // exact model, as PairCollides answers each; cells: every robot's grid
  // cell of these TCPs (3 per robot, Table::CellsOf). With the table's
  // CELL_BOUNDS it tests only the body pairs that can meet in those cells
  // and computes each robot's bodies at most once for all its pairs
  // (common/model/cell_bounds.h: why the answers are the same).
  uint64_t Collisions(const double* tcp, const uint32_t* cells, uint64_t pairs) const noexcept;
  // Collisions(tcp[q], cells[q], bit k) != 0 for each of n queries of the
  // one pair k (n <= MaxGroup()), as bit q of the result: their arms
  // side by side in one ExactChecker::PairStates call, so a batch's
  // boundary queries fill the lanes (the same bodies, so the same answers).
  uint32_t PairCollisions(int k, const double* const* tcp, const uint32_t* const* cells,
                          int n) const noexcept;
  static int MaxGroup();
  // Starts loading what PairCollisions will read for pair k in these
  // cells (their CELL_BOUNDS records), so that a group's misses overlap
  // its gathering. Reads nothing.
  void PrefetchPair(int k, const uint32_t* cells) const noexcept;
  // The checker itself (for the motion advancement, motion_advance.h).
  const ExactChecker& checker() const;

 private:
  struct Impl;
  explicit ExactFallback(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_EXACT_FALLBACK_H_
