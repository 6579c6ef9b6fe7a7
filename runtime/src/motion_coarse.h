// The coarse map of a pair for the motion walk (motion.cc): per level, one
// bit per coarse cell of the pair's unfolded 6D grid, a coarse cell being a
// box of 2^shift[j] fine cells along axis j. A clear bit
// means every fine cell of the box is free for the pair; a set bit means
// nothing (some may be free). The walk skips the crossings inside a clear
// coarse cell of a level wide enough (jump_levels) without looking up
// their cells (motion.cc: the jump), or inside the larger box of clear
// coarse cells around it that the clearance gives.
//
// Built at open from the pair's nodes (the not-free cells: for a
// three-valued table the boundary and colliding cells both), in memory
// only. Why it is conservative: every not-free cell lies in the key box of
// some node and, for 5D and 4D layouts, in that node's payload at its
// split-axis indices; each node marks every coarse cell meeting its key box
// times each of its payload's ranges (an interval of the 5D split axis, or
// one row's column range of a 4D slice); a folded pair's node stands for
// its cells and their reflections (FoldCell), and marks both.
// The clearance is exact arithmetic on the bits of one level.
// tests/runtime/motion_coarse_test.cc checks every fine cell of small
// tables against the map and every clearance box against its level, each
// with a negative control.
#ifndef CTAB_RUNTIME_SRC_MOTION_COARSE_H_
#define CTAB_RUNTIME_SRC_MOTION_COARSE_H_

#include <array>
#include <cstdint>
#include <vector>

#include "runtime/src/table_view.h"

namespace ctab::rt {

// One level: one bit per coarse cell of 2^shift[j] fine cells along axis j.
struct CoarseLevel {
  std::vector<uint64_t> bits;
  std::array<int, 6> shift{};  // coarse index along axis j = fine index >> shift[j]
  std::array<uint32_t, 6> stride{};  // weight of axis j's coarse index in the bit index

  // True if the coarse cell of unfolded fine cell c (each index < its
  // grid count) holds only free cells. REQUIRES: bits not empty.
  bool Free(const uint32_t* c) const noexcept {
    uint64_t i = 0;
    for (int j = 0; j < 6; ++j) i += uint64_t{c[j] >> shift[j]} * stride[j];
    return ((bits[i >> 6] >> (i & 63)) & 1u) == 0;
  }
};

// Levels coarsest first: at most 2, 4, 8 and 16 coarse cells per axis
// (each level's cells are the unions of 2 cells per axis of the next; at
// most 8 B + 512 B + 32 KiB + 2 MiB: the walk reads the coarse levels from
// L1/L2 where the bitmap of the cells is mostly a DRAM access).
inline constexpr int kCoarseLevels = 4;
// The level the clearance is kept for (at most 8 coarse cells per axis:
// one byte per coarse cell, at most 256 KiB).
inline constexpr int kClearanceLevel = kCoarseLevels - 2;
inline constexpr int kMinJumpCells = 4;
struct CoarseMap {
  CoarseLevel level[kCoarseLevels];
  int levels = 0;  // 0: no map (the walk looks up every cell)
  // The walk jumps only from a clear cell of the first jump_levels levels
  // (those whose coarse cells span at least kMinJumpCells fine cells on
  // every axis): a jump costs several crossings' work, and through a
  // smaller box the segment makes too few crossings to repay it (the
  // crossing steps skip nothing there that is not free anyway).
  int jump_levels = 0;
  // Per coarse cell of level kClearanceLevel (in its bit order): -1 if
  // set, else the largest r (at most 127) such that every coarse cell of
  // that level within Chebyshev distance r of it (in coarse cells, clipped
  // to the grid) is clear, i.e. a box of free fine cells around it larger
  // than its own coarse cell when r > 0 (the walk's jump through a box).
  std::vector<int8_t> clearance;
  std::array<uint32_t, 6> cells{};  // the pair's unfolded fine counts

  // The clearance of the coarse cell of fine cell c (REQUIRES: not empty).
  int ClearRadius(const uint32_t* c) const noexcept {
    const CoarseLevel& m = level[kClearanceLevel];
    uint64_t i = 0;
    for (int j = 0; j < 6; ++j) i += uint64_t{c[j] >> m.shift[j]} * m.stride[j];
    return clearance[i];
  }

  bool empty() const { return levels == 0; }
  // The coarsest level whose cell of c is free, or -1.
  int FreeLevel(const uint32_t* c) const noexcept {
    for (int l = 0; l < levels; ++l) {
      if (level[l].Free(c)) return l;
    }
    return -1;
  }
};

// Test hook: a mutation of the build that must be caught by the tests.
enum class CoarseBuild { kNormal, kDropReflection, kClearanceOneTooFar };

// Builds *out for verified pair p. False (out left empty) if memory is
// short; a pair without nodes gets an all-clear map.
bool BuildCoarseMap(const PairView& p, CoarseMap* out,
                    CoarseBuild mode = CoarseBuild::kNormal) noexcept;

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_MOTION_COARSE_H_
