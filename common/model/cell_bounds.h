// Per-robot-cell bounds of the bodies, for pruning the exact check
// (docs/cell-model.md Section 4, "Pruning by cell bounds"; the CELL_BOUNDS section of
// schemas/table_format.md): for every grid cell of every robot, one
// axis-aligned box in W per body that contains that body, as the exact
// model computes it, for every TCP the grid maps to the cell. The boxes
// are stored on one coarse integer grid shared by all robots of a table
// (bytes, rounded outward), so two robots' boxes compare as integers.
//
// Why pruning with them changes no answer: if body i of robot a's box and
// body j of robot b's box are disjoint as integer intervals on some axis,
// the real boxes are at least 3 grid steps apart on it (each stored bound
// is at least one step outside the real one), far more than the 1e-9 m
// that makes the exact check's AABB pre-test skip the pair
// (exact_check.cc): the full check never runs the SAT for that pair
// either. So testing only the body pairs MeetingPairs returns, and
// computing only the bodies they name, gives the full check's answer. A
// cell where some TCP might be unreachable for some arm stores the whole
// range for every body, so every body of both robots is computed there and
// unreachability is seen as by the full check.
//
// Standard library and the model's Obb header (kMaxBodies) only.
#ifndef CTAB_COMMON_MODEL_CELL_BOUNDS_H_
#define CTAB_COMMON_MODEL_CELL_BOUNDS_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "common/model/obb.h"

namespace ctab {

// Bytes per body per robot cell: lo x, y, z, then hi x, y, z.
inline constexpr int kCellBoundBytes = 6;
// The integer grid's largest value (bytes).
inline constexpr int kCellBoundMax = 255;

// Which body pairs of one robot pair the exact check tests: bit j of
// rows[i] tests body i of the pair's first robot against body j of its
// second. need_a / need_b: the bodies of each robot some test uses.
struct BodyPairMask {
  std::array<uint16_t, kMaxBodies> rows{};
  uint16_t need_a = 0, need_b = 0;
};

// Every body pair of robots with na and nb bodies: the full check.
inline BodyPairMask AllBodyPairs(int na, int nb) {
  BodyPairMask m;
  const uint16_t all_b = static_cast<uint16_t>((1u << nb) - 1);
  for (int i = 0; i < na; ++i) m.rows[i] = all_b;
  m.need_a = static_cast<uint16_t>((1u << na) - 1);
  m.need_b = nb > 0 && na > 0 ? all_b : 0;
  return m;
}

// The body pairs whose stored boxes overlap: cell_a holds na boxes of
// robot a's cell (kCellBoundBytes each), cell_b nb of robot b's.
inline BodyPairMask MeetingPairs(const uint8_t* cell_a, int na, const uint8_t* cell_b, int nb) {
  BodyPairMask m;
  for (int i = 0; i < na; ++i) {
    const uint8_t* x = cell_a + kCellBoundBytes * i;
    unsigned row = 0;
    for (int j = 0; j < nb; ++j) {
      const uint8_t* y = cell_b + kCellBoundBytes * j;
      // Closed intervals overlap on every axis (no branch: & not &&).
      const bool meet = (x[0] <= y[3]) & (y[0] <= x[3]) & (x[1] <= y[4]) & (y[1] <= x[4]) &
                        (x[2] <= y[5]) & (y[2] <= x[5]);
      row |= unsigned{meet} << j;
    }
    m.rows[i] = static_cast<uint16_t>(row);
    m.need_a = static_cast<uint16_t>(m.need_a | (unsigned{row != 0} << i));
    m.need_b = static_cast<uint16_t>(m.need_b | row);
  }
  return m;
}

// The integer grid of one axis: value q stands for origin + q * step.
struct BoundAxis {
  double origin = 0;
  double step = 1;
};

// Outward quantisation with a one-step guard, so that rounding in the
// division cannot move a bound inward: origin + QuantizeLo(v) * step is at
// least one step below v, origin + QuantizeHi(v) * step one step above
// (clamped to the grid; the builder chooses origin and step so that no
// bound of a body needs clamping: BoundAxisOver).
inline uint8_t QuantizeLo(double v, const BoundAxis& a) {
  const double q = std::floor((v - a.origin) / a.step) - 1.0;
  return static_cast<uint8_t>(std::clamp(q, 0.0, static_cast<double>(kCellBoundMax)));
}
inline uint8_t QuantizeHi(double v, const BoundAxis& a) {
  const double q = std::ceil((v - a.origin) / a.step) + 1.0;
  return static_cast<uint8_t>(std::clamp(q, 0.0, static_cast<double>(kCellBoundMax)));
}
inline double Dequantize(uint8_t q, const BoundAxis& a) { return a.origin + q * a.step; }

// A grid for values in [lo, hi] (lo <= hi finite): every quantised bound
// lies in [2, 253], so clamping never applies to them.
inline BoundAxis BoundAxisOver(double lo, double hi) {
  BoundAxis a;
  const double span = std::max(hi - lo, 1e-6);
  a.step = span / (kCellBoundMax - 7);
  a.origin = lo - 3.0 * a.step;
  return a;
}

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_CELL_BOUNDS_H_
