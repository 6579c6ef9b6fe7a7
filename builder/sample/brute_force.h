// The reference sampler: every 6D cell of a pair, every body pair, the SAT,
// no culling at all. Kept in the code so tests (and the benchmark) can show
// the fast sampler (sampler.h) marks exactly the same cells.
#ifndef CTAB_BUILDER_SAMPLE_BRUTE_FORCE_H_
#define CTAB_BUILDER_SAMPLE_BRUTE_FORCE_H_

#include <array>
#include <cstdint>
#include <vector>

#include "builder/sample/node_list.h"
#include "builder/sample/pair_space.h"
#include "builder/swept/moving_bodies.h"
#include "builder/sample/robot_cells.h"

namespace ctab {

// Linear index of a 6D cell over the stored axis_cells (axis 0 slowest).
uint64_t Linear6(const PairSpace& space, const uint32_t* c6);
void Unlinear6(const PairSpace& space, uint64_t linear, uint32_t* c6);

// True if cells c6 (a's x,y,z then b's) collide: every body pair, SAT only.
bool BruteForceCellCollides(const RobotCells& a, const RobotCells& b, const uint32_t* c6);

// The colliding 6D cells of the pair's stored space, as sorted Linear6
// indices. `a_first`/`a_count` restrict robot a's x index (for timing a
// subset); the default covers everything. OpenMP over a's cells.
std::vector<uint64_t> BruteForceColliding(const PairSpace& space, const RobotCells& a,
                                          const RobotCells& b, int threads,
                                          uint32_t a_first = 0, uint32_t a_count = ~0u);

// The number of colliding 6D cells inside the key-space node (code, level)
// (all its key cells times every split cell), brute force. For timing the
// reference on a subset of a large space. Single-threaded.
uint64_t BruteForceCountInNode(const PairSpace& space, const RobotCells& a, const RobotCells& b,
                               uint64_t code, int level);

// What proves a robot cell's bodies collide with another's: its cores and
// its moving bodies (colliding_cells.h).
struct CellWitnesses {
  std::vector<Obb> cores;
  std::vector<MovingBox> moving;
};

// Three-valued reference (colliding_cells.h), every stored 6D cell, no
// culling: 0 free (swept bodies apart, BruteForceCellCollides false), 2
// colliding (swept bodies meet and some core pair overlaps by the SAT or
// some moving-body pair overlaps everywhere, for a folded pair at the cell
// and at its mirror), 1 boundary otherwise. Indexed by Linear6 over
// space.axis_cells. `witnesses_a`/`_b` per cell in RobotCells::Index order
// (a plain layout, so the reference shares no code with RobotCores).
std::vector<uint8_t> BruteForceThreeValued(const PairSpace& space, const RobotCells& a,
                                           const RobotCells& b,
                                           const std::vector<CellWitnesses>& witnesses_a,
                                           const std::vector<CellWitnesses>& witnesses_b);

}  // namespace ctab

#endif  // CTAB_BUILDER_SAMPLE_BRUTE_FORCE_H_
