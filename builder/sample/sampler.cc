#include "builder/sample/sampler.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "builder/sample/fast_sat.h"
#include "common/model/sat.h"

namespace ctab {

namespace {

// Moves p to the nearest point of `box` with half extents scaled by f.
Eigen::Vector3d ClampInto(const Obb& box, double f, const Eigen::Vector3d& p) {
  Eigen::Vector3d q = box.axes.transpose() * (p - box.center);
  for (int k = 0; k < 3; ++k) q[k] = std::clamp(q[k], -f * box.half[k], f * box.half[k]);
  return box.center + box.axes * q;
}

// If p lies inside `box` by at least kWitnessMargin along every axis,
// returns true. Otherwise moves p to the nearest point of the box's core
// (half extents scaled by `core`) and returns false. One projection onto
// the box's axes serves both (ClampInto and Obb::Contains would each make
// their own).
bool InsideOrClamp(const Obb& box, double core, Eigen::Vector3d* p) {
  const Eigen::Vector3d q = box.axes.transpose() * (*p - box.center);
  bool inside = true;
  for (int k = 0; k < 3; ++k) {
    // Written as !(<=) so that a NaN is never "inside" (as Obb::Contains).
    inside = inside && (std::abs(q[k]) <= box.half[k] - kWitnessMargin);
  }
  if (inside) return true;
  Eigen::Vector3d c;
  for (int k = 0; k < 3; ++k) c[k] = std::clamp(q[k], -core * box.half[k], core * box.half[k]);
  *p = box.center + box.axes * c;
  return false;
}

}  // namespace

PairSampler::PairSampler(const PairSpace& space, const RobotCells& a, const RobotCells& b,
                         LanesKernel kernel)
    : space_(space),
      space6_(MakePairSpace(space.robot_a, space.robot_b, Layout::k6D, {}, space.folded,
                            {a.grid()[0], a.grid()[1], a.grid()[2]})),
      a_(a),
      b_(b),
      mask_pairs_(a.body_count() * b.body_count() <= kMaskPairs),
      aabb_lanes_(AabbLanesFor(kernel)),
      obb_lanes_(ObbLanesFor(kernel)) {
  // The scalar kernel tests lane by lane what CellHit tests cell by cell:
  // without SIMD the cell loop (with its culling of robot a's cells) is
  // faster, so the lanes are used only with a SIMD kernel.
  bool lanes = kernel != LanesKernel::kScalar;
  for (int t = 0; t < 3; ++t) lanes = lanes && a.grid()[t] >= 2 && b.grid()[t] >= 2;
  if (lanes) {
    const int nb = b.body_count();
    for (int t = 0; t < 3; ++t) lane_blocks_[t] = b.grid()[t] / 2;
    const uint64_t blocks = uint64_t{lane_blocks_[0]} * lane_blocks_[1] * lane_blocks_[2];
    b_lanes_.resize(blocks * nb);
    b_cell_lanes_.resize(blocks);
    for (uint32_t x = 0; x < b.grid()[0]; ++x) {
      for (uint32_t y = 0; y < b.grid()[1]; ++y) {
        for (uint32_t z = 0; z < b.grid()[2]; ++z) {
          const uint64_t block =
              (uint64_t{x / 2} * lane_blocks_[1] + y / 2) * lane_blocks_[2] + z / 2;
          const int lane = static_cast<int>(4 * (x % 2) + 2 * (y % 2) + z % 2);
          const uint64_t c = b.Index(x, y, z);
          for (int k = 0; k < nb; ++k) {
            b_lanes_[block * nb + k].Set(lane, b.body(c, k), b.body_aabbs(c)[k]);
          }
          b_cell_lanes_[block].Set(lane, b.aabb(c));
        }
      }
    }
  }
  pyramid_[0] = CullingPyramid(space_, 0, a);
  pyramid_[1] = CullingPyramid(space_, 1, b);
  if (space_.split_count == 0) {
    pyramid6_[0] = pyramid_[0];
    pyramid6_[1] = pyramid_[1];
  } else {
    pyramid6_[0] = CullingPyramid(space6_, 0, a);
    pyramid6_[1] = CullingPyramid(space6_, 1, b);
  }
}

bool PairSampler::NodeMayCollide(uint64_t code, int level) const {
  uint32_t idx[kMaxMortonAxes];
  space_.key.Decode(code, idx);
  std::array<uint32_t, 6> c6{};
  for (int j = 0; j < space_.key_count; ++j) c6[space_.key_axes[j]] = idx[j];
  return BlocksMayCollide(pyramid_[0], level, pyramid_[0].Block(level, {c6[0], c6[1], c6[2]}),
                          pyramid_[1], level, pyramid_[1].Block(level, {c6[3], c6[4], c6[5]}));
}

// ---- The 6D recursion ------------------------------------------------------

bool PairSampler::Overlaps6(int level, const uint32_t* idx, int* hint) const {
  return BlocksMayCollide(pyramid6_[0], level, pyramid6_[0].Block(level, {idx[0], idx[1], idx[2]}),
                          pyramid6_[1], level, pyramid6_[1].Block(level, {idx[3], idx[4], idx[5]}),
                          hint);
}

PairSampler::Range PairSampler::SideRange6(int side, int level, const uint32_t* idx) const {
  Range r;
  for (int t = 0; t < 3; ++t) {
    r.lo[t] = idx[3 * side + t];
    r.len[t] = std::min<uint32_t>(space6_.axis_cells[3 * side + t], 1u << level);
  }
  return r;
}

bool PairSampler::NodeFull6(int level, const uint32_t* idx, int hint) const {
  const Range ra = SideRange6(0, level, idx);
  const Range rb = SideRange6(1, level, idx);
  auto cell = [](const RobotCells& cells, const Range& r, bool high) {
    return cells.Index(r.lo[0] + (high ? r.len[0] - 1 : 0), r.lo[1] + (high ? r.len[1] - 1 : 0),
                       r.lo[2] + (high ? r.len[2] - 1 : 0));
  };
  const uint64_t a_lo = cell(a_, ra, false), a_hi = cell(a_, ra, true);
  const uint64_t b_lo = cell(b_, rb, false), b_hi = cell(b_, rb, true);
  const int nb = b_.body_count();
  const int pairs = a_.body_count() * nb;
  // Only the body pair of the last cell hit when there is one: it is
  // usually the colliding pair, and every failed try costs a few cell tests
  // (measured on two_delta_fine: trying every pair costs 20 % more time).
  const int last = hint >= 0 ? 0 : pairs;
  for (int t = -1; t < last; ++t) {
    const int pair = t < 0 ? hint : t;
    if (pair < 0 || (t >= 0 && pair == hint)) continue;
    const int i = pair / nb, j = pair % nb;
    const Obb& ai0 = a_.body(a_lo, i);
    const Obb& ai1 = a_.body(a_hi, i);
    const Obb& bj0 = b_.body(b_lo, j);
    const Obb& bj1 = b_.body(b_hi, j);
    // A witness lies in all four extreme bodies, so both extreme cell pairs
    // must overlap through (i, j): their AABBs, then their SATs, reject most
    // nodes that are not full for the price of two SATs, before the 16
    // projections below. Measured on two_delta_fine 4D single-thread: the
    // SATs take 8.81 -> 8.45 s CPU (adding the two crossed pairs: 8.49 s).
    if (!a_.body_aabbs(a_lo)[i].Overlaps(b_.body_aabbs(b_lo)[j]) ||
        !a_.body_aabbs(a_hi)[i].Overlaps(b_.body_aabbs(b_hi)[j]) || !FastObbOverlap(ai0, bj0) ||
        !FastObbOverlap(ai1, bj1)) {
      continue;
    }
    // Phase 1: cyclic projections onto the bodies of the two extreme cells
    // of each robot's block, shrunk slightly (kCore) for depth: bodies move
    // nearly linearly across a block, so a point common to the extremes
    // usually lies in most cells' bodies between them.
    // Iterations: 4 (was 8) measured 2 % less CPU on two_delta_fine
    // single-thread (11.65 -> 11.4 s) and 2 no better than 4.
    constexpr double kCore = 0.9;
    constexpr int kIterations = 4;
    Eigen::Vector3d p = 0.25 * (ai0.center + ai1.center + bj0.center + bj1.center);
    for (int it = 0; it < kIterations; ++it) {
      p = ClampInto(bj1, kCore,
                    ClampInto(ai1, kCore, ClampInto(bj0, kCore, ClampInto(ai0, kCore, p))));
    }
    // Gate for phase 2: the point must already be near all four extreme
    // bodies (outside each by at most kGate of its half extent per axis).
    // Far from them the node is rarely full, and a failed phase 2 costs
    // about as much as the cell tests it hoped to save. Measured on
    // two_delta_fine 4D single-thread (CPU s, at 8 sweeps): no phase 2
    // 11.46, only when inside all four 10.30, kGate 0.05 10.31, 0.2 9.88,
    // 0.5 9.46, 1.0 9.68, unbounded 10.78.
    constexpr double kGate = 0.5;
    bool near = true;
    for (const Obb* box : {&ai0, &bj0, &ai1, &bj1}) {
      const Eigen::Vector3d q = box->axes.transpose() * (p - box->center);
      for (int k = 0; k < 3; ++k) near = near && std::abs(q[k]) <= (1.0 + kGate) * box->half[k];
    }
    if (!near) continue;
    // Phase 2: sweeps over body i of every robot-a cell and body j of every
    // robot-b cell of the node (extremes first, as phase 1 left p there),
    // clamping p into each body that does not hold it deeply. A sweep that
    // moves p for no body has checked p against every body of the node:
    // then p lies, by kWitnessMargin, inside body i of every robot-a cell
    // and body j of every robot-b cell, so every cell pair of the node
    // overlaps (ObbOverlap reports a true overlap deeper than its 1e-12
    // epsilon) and the node is full. The sweeps only decide speed; the
    // answer is that final check. kSweeps = 8: 16 measured no better
    // (9.58 vs 9.46 s above), and most successes need 2 to 4.
    constexpr int kSweeps = 8;
    for (int sweep = 0; sweep < kSweeps; ++sweep) {
      bool moved = !InsideOrClamp(ai0, kCore, &p);
      moved = !InsideOrClamp(bj0, kCore, &p) || moved;
      moved = !InsideOrClamp(ai1, kCore, &p) || moved;
      moved = !InsideOrClamp(bj1, kCore, &p) || moved;
      for (int side = 0; side < 2; ++side) {
        const RobotCells& cells = side == 0 ? a_ : b_;
        const Range& r = side == 0 ? ra : rb;
        const int k = side == 0 ? i : j;
        for (uint32_t x = r.lo[0]; x < r.lo[0] + r.len[0]; ++x) {
          for (uint32_t y = r.lo[1]; y < r.lo[1] + r.len[1]; ++y) {
            for (uint32_t z = r.lo[2]; z < r.lo[2] + r.len[2]; ++z) {
              moved = !InsideOrClamp(cells.body(cells.Index(x, y, z), k), kCore, &p) || moved;
            }
          }
        }
      }
      if (!moved) return true;
    }
  }
  return false;
}

// CellPairCollides restricted to the pairs the blocks above allow. Inline:
// Visit6 calls it in its child loop for the cells of a level-1 node, rather
// than recursing once per cell (two_delta_fine 4D single-thread: 7.7 -> 7.56 s CPU).
inline bool PairSampler::CellHit(const uint32_t* idx, int* hint, uint64_t allowed) const {
  const uint64_t ca = a_.Index(idx[0], idx[1], idx[2]);
  const uint64_t cb = b_.Index(idx[3], idx[4], idx[5]);
  return a_.aabb(ca).Overlaps(b_.aabb(cb)) &&
         AnyBodyPairOverlaps(a_.bodies(ca), a_.body_aabbs(ca), a_.body_count(), b_.bodies(cb),
                             b_.body_aabbs(cb), b_.body_count(), &b_.aabb(cb), hint, allowed);
}

PairSampler::Visit PairSampler::Visit6(int level, uint64_t code, const uint32_t* idx, NodeList* out,
                                       int* hint, uint64_t allowed) const {
  const uint64_t kOne = 1;  // the 6D payload: one word, bit 0 = colliding
  if (level == 0) {
    return {true, CellHit(idx, hint, allowed) ? out->dict.Intern(&kOne) : kEmptyPayload};
  }
  // A level-1 node with lanes and pair masks: the mask below (empty iff no
  // allowed pair's block boxes meet) decides alone, as Overlaps6 false
  // implies an empty mask and an empty mask leaves VisitLeaves nothing to
  // test (so the node is free either way).
  const bool mask_decides = level == 1 && mask_pairs_ && !b_lanes_.empty();
  if (!mask_decides && !Overlaps6(level, idx, &hint[1])) return {true, kEmptyPayload};
  // Not at level 1 with lanes: VisitLeaves tests its 64 cells for about
  // what a NodeFull6 attempt costs, and it answers every time. Measured on
  // two_delta_fine 4D symmetry off, single thread (user s, twice each):
  // NodeFull6 from level 1 7.86, 8.24; from level 2 7.08, 7.21; from
  // level 3 7.23, 7.84.
  const int full_from = b_lanes_.empty() ? 1 : 2;
  if (level >= full_from && NodeFull6(level, idx, hint[0])) {
    return {true, out->dict.Intern(&kOne)};
  }
  // The node is visited cell by cell below: first narrow the body pairs to
  // those whose block boxes at this level overlap. A pair whose block boxes
  // are apart is apart in every cell pair of the node (each cell's body lies
  // in its block's box), so the cells below need not test it: the same
  // argument as dropping a node whose every pair is apart.
  if (mask_pairs_) {
    allowed = BlockPairsMayCollide(
        pyramid6_[0], level, pyramid6_[0].Block(level, {idx[0], idx[1], idx[2]}), pyramid6_[1],
        level, pyramid6_[1].Block(level, {idx[3], idx[4], idx[5]}), allowed);
    if (allowed == 0) return {true, kEmptyPayload};
  }

  const MortonSpace& key = space6_.key;
  const int child_level = level - 1;
  const int cb = key.child_bits(child_level);
  if (child_level == 0 && cb == 6 && !b_lanes_.empty()) {
    return VisitLeaves(code, idx, out, hint, allowed);
  }
  const int shift = key.span_bits(child_level);
  // Axes that split at this level, in code order (axis 0 most significant).
  int split_axes[kMaxMortonAxes];
  int m = 0;
  for (int j = 0; j < 6; ++j) {
    if (key.bits(j) > child_level) split_axes[m++] = j;
  }
  // Mixed-level culling: each robot's child block against the other
  // robot's whole (parent-level) block. A node has at most 8 distinct child
  // blocks per robot, so 16 tests can drop many of its up to 64 children
  // before their own (both child-level) test. Above single cells only for
  // robot b: robot a's 8 tests already drop most children, and a cell the
  // b-side tests would drop costs about what they do. Measured single-thread
  // CPU on two_delta_fine (both sides always / robot a only at cells):
  // 4D 8.09 -> 7.70 s, 4D unfolded 13.76 -> 12.72 s, 6D 9.45 -> 8.88 s;
  // testing neither side at cells, 6D 9.14 s.
  const bool test_b = child_level > 0;
  const uint64_t parent_block[2] = {pyramid6_[0].Block(level, {idx[0], idx[1], idx[2]}),
                                    pyramid6_[1].Block(level, {idx[3], idx[4], idx[5]})};
  constexpr int kMaxChildBlocks = 8;  // 2^3: a robot has three axes
  uint64_t seen_block[2][kMaxChildBlocks];
  bool seen_ok[2][kMaxChildBlocks];
  int seen_count[2] = {0, 0};
  auto side_may_collide = [&](int side, const uint32_t* c) {
    const uint64_t block =
        pyramid6_[side].Block(child_level, {c[3 * side], c[3 * side + 1], c[3 * side + 2]});
    for (int i = 0; i < seen_count[side]; ++i) {
      if (seen_block[side][i] == block) return seen_ok[side][i];
    }
    const bool ok = side == 0 ? BlocksMayCollide(pyramid6_[0], child_level, block, pyramid6_[1],
                                                 level, parent_block[1], &hint[1], allowed)
                              : BlocksMayCollide(pyramid6_[0], level, parent_block[0], pyramid6_[1],
                                                 child_level, block, &hint[1], allowed);
    if (seen_count[side] < kMaxChildBlocks) {
      seen_block[side][seen_count[side]] = block;
      seen_ok[side][seen_count[side]++] = ok;
    }
    return ok;
  };

  const uint32_t children = 1u << cb;
  uint32_t one_id = kEmptyPayload;
  bool uniform = true;
  uint32_t common = 0;
  uint32_t pushed = 0;
  uint32_t child[6];
  for (uint32_t c = 0; c < children; ++c) {
    for (int j = 0; j < 6; ++j) child[j] = idx[j];
    for (int p = 0; p < m; ++p) child[split_axes[p]] |= ((c >> (m - 1 - p)) & 1u) << child_level;
    const uint64_t child_code = code + (uint64_t{c} << shift);
    Visit v{true, kEmptyPayload};
    if (side_may_collide(0, child) && (!test_b || side_may_collide(1, child))) {
      if (child_level > 0) {
        v = Visit6(child_level, child_code, child, out, hint, allowed);
      } else if (CellHit(child, hint, allowed)) {
        // Interning the same payload again returns the same id and changes
        // nothing, so one call per node serves all its colliding cells.
        if (one_id == kEmptyPayload) one_id = out->dict.Intern(&kOne);
        v.id = one_id;
      }
    }
    if (v.uniform && v.id != kEmptyPayload) {
      out->Push(child_code, static_cast<uint8_t>(child_level), v.id);
      ++pushed;
    }
    if (c == 0) {
      uniform = v.uniform;
      common = v.id;
    } else if (!v.uniform || v.id != common) {
      uniform = false;
    }
  }
  if (uniform) {
    // Every child was pushed just now (or none was, when all are free).
    out->Pop(pushed);
    return {true, common};
  }
  return {false, 0};
}

// At child level 0 with every axis splitting, child c of the node is robot
// a's cell idx[0..2] + (c >> 5, (c >> 4) & 1, (c >> 3) & 1) against robot
// b's cell idx[3..5] + (c >> 2 & 1, c >> 1 & 1, c & 1) (axis 0 the most
// significant code bit): a-cell c >> 3 against lane c & 7 of b's block.
// The hits of an a-cell are, per lane, CellHit's answer: the cell AABBs,
// then per allowed body pair the body AABBs and the SAT, ORed (the order of
// the pairs, the hint and stopping once every lane hit change the cost
// only). The outputs are pushed as Visit6's loop pushes them. Visit6's
// child test (robot a's cell against robot b's whole node block) is not
// made: it only culls, and one lanes call costs about what that scalar test
// did (two_delta_fine 4D symmetry off, single thread: 8.7-9.0 s user with
// it, 7.75 s without).
PairSampler::Visit PairSampler::VisitLeaves(uint64_t code, const uint32_t* idx, NodeList* out,
                                            int* hint, uint64_t allowed) const {
  const uint64_t kOne = 1;
  const int na = a_.body_count(), nb = b_.body_count();
  const int pairs = na * nb;
  const uint64_t lane_block =
      (uint64_t{idx[3] / 2} * lane_blocks_[1] + idx[4] / 2) * lane_blocks_[2] + idx[5] / 2;
  const ObbLanes* lanes = &b_lanes_[lane_block * nb];
  const AabbLanes& cell_lanes = b_cell_lanes_[lane_block];
  constexpr uint32_t kAllLanes = (1u << kLanes) - 1;
  uint32_t hits[8];
  for (uint32_t al = 0; al < 8; ++al) {
    hits[al] = 0;
    const uint32_t x = idx[0] + (al >> 2), y = idx[1] + ((al >> 1) & 1u), z = idx[2] + (al & 1u);
    const uint64_t ca = a_.Index(x, y, z);
    const uint32_t todo = aabb_lanes_(a_.aabb(ca), cell_lanes, kAllLanes);
    if (todo == 0) continue;
    const Obb* oa = a_.bodies(ca);
    const Aabb* aa = a_.body_aabbs(ca);
    uint32_t hit = 0;
    const int first = hint[0];
    if (first >= 0 && first < pairs && PairAllowed(allowed, first)) {
      hit = obb_lanes_(oa[first / nb], aa[first / nb], lanes[first % nb], todo);
    }
    auto test = [&](int pair) {
      const uint32_t h = obb_lanes_(oa[pair / nb], aa[pair / nb], lanes[pair % nb], todo & ~hit);
      if (h != 0) {
        hit |= h;
        hint[0] = pair;
      }
    };
    if (mask_pairs_) {
      // The allowed pairs' bits (pairs <= 64 here), the hint's cleared.
      uint64_t rest = pairs == kMaskPairs ? allowed : allowed & ((uint64_t{1} << pairs) - 1);
      if (first >= 0 && first < pairs) rest &= ~(uint64_t{1} << first);
      for (; rest != 0 && hit != todo; rest &= rest - 1) test(__builtin_ctzll(rest));
    } else {
      for (int pair = 0; pair < pairs && hit != todo; ++pair) {
        if (pair != first && PairAllowed(allowed, pair)) test(pair);
      }
    }
    hits[al] = hit;
  }
  // Visit6's loop would push every colliding child and pop them all again
  // if the 64 are uniform: the same list, decided first.
  uint32_t any = 0, all = kAllLanes;
  for (uint32_t h : hits) {
    any |= h;
    all &= h;
  }
  if (any == 0) return {true, kEmptyPayload};
  const uint32_t one_id = out->dict.Intern(&kOne);
  if (all == kAllLanes) return {true, one_id};
  const int shift = space6_.key.span_bits(0);
  for (uint32_t c = 0; c < 64; ++c) {
    if (((hits[c >> 3] >> (c & 7u)) & 1u) != 0) {
      out->Push(code + (uint64_t{c} << shift), 0, one_id);
    }
  }
  return {false, 0};
}

void PairSampler::Sample6(uint64_t code, int level, NodeList* out, int* hint) const {
  uint32_t idx[kMaxMortonAxes];
  space6_.key.Decode(code, idx);
  const Visit v = Visit6(level, code, idx, out, hint, kAllPairs);
  if (v.uniform && v.id != kEmptyPayload) out->Push(code, static_cast<uint8_t>(level), v.id);
}

// ---- Layouts with split axes -----------------------------------------------

PairSampler::Visit PairSampler::VisitRaster(int level, uint64_t code, uint64_t block_code,
                                            const uint64_t* raster, NodeList* out) const {
  const uint32_t words = space_.payload_words();
  if (level == 0) return {true, out->dict.Intern(raster + (code - block_code) * words)};
  const MortonSpace& key = space_.key;
  const int child_level = level - 1;
  const int shift = key.span_bits(child_level);
  const uint32_t children = 1u << key.child_bits(child_level);
  bool uniform = true;
  uint32_t common = 0;
  uint32_t pushed = 0;
  for (uint32_t c = 0; c < children; ++c) {
    const uint64_t child_code = code + (uint64_t{c} << shift);
    const Visit v = VisitRaster(child_level, child_code, block_code, raster, out);
    if (v.uniform && v.id != kEmptyPayload) {
      out->Push(child_code, static_cast<uint8_t>(child_level), v.id);
      ++pushed;
    }
    if (c == 0) {
      uniform = v.uniform;
      common = v.id;
    } else if (!v.uniform || v.id != common) {
      uniform = false;
    }
  }
  if (uniform) {
    out->Pop(pushed);
    return {true, common};
  }
  return {false, 0};
}

void PairSampler::SampleNode(uint64_t code, int level, NodeList* out) const {
  int hint[2] = {-1, -1};
  if (space_.split_count == 0) {
    Sample6(code, level, out, hint);
    return;
  }
  // The whole block first: its block boxes (split axes in full) contain
  // every body of its cells, so if no body pair's boxes meet, no cell pair
  // of the block collides (the argument of every culling test here).
  if (!NodeMayCollide(code, level)) return;
  // The block's 6D box: key axes as the key node, split axes in full. It
  // is the union of the level-`level` 6D nodes along the split axes.
  uint32_t key_idx[kMaxMortonAxes];
  space_.key.Decode(code, key_idx);
  std::array<uint32_t, 6> lo{}, len{}, step{};
  for (int j = 0; j < 6; ++j) {
    len[j] = space_.axis_cells[j];
    step[j] = std::min<uint32_t>(space_.axis_cells[j], 1u << level);
  }
  for (int j = 0; j < space_.key_count; ++j) {
    lo[space_.key_axes[j]] = key_idx[j];
    len[space_.key_axes[j]] = step[space_.key_axes[j]];
  }
  const uint32_t words = space_.payload_words();
  const uint64_t key_cells = uint64_t{1} << space_.key.span_bits(level);
  std::vector<uint64_t> raster(key_cells * words, 0);
  NodeList cells6(1);
  const int s0 = space_.split[0];
  const int s1 = space_.split_count == 2 ? space_.split[1] : -1;
  const uint32_t n1 = s1 >= 0 ? space_.axis_cells[s1] : 1;
  // Split axes on different robots (z and z' by default): each robot's
  // level-`level` 6D block at each position along its split axis, against
  // the other robot's whole block (its split axis in full, pyramid_). A
  // position that misses leaves free every 6D node of its row, so 2 * 16
  // tests on two_delta_fine replace many of the 256 node tests.
  const bool cross = s1 >= 0 && s0 / 3 != s1 / 3;
  uint64_t may[2] = {0, 0};           // bit w / step: may collide
  bool filtered[2] = {false, false};  // may[t] was computed
  if (cross) {
    for (int t = 0; t < 2; ++t) {
      const int axis = t == 0 ? s0 : s1;
      const int side = axis / 3, other = 1 - side;
      const uint64_t whole =
          pyramid_[other].Block(level, {lo[3 * other], lo[3 * other + 1], lo[3 * other + 2]});
      // At most 64 positions fit the mask: beyond that, no filtering.
      if (len[axis] / step[axis] > 64) continue;
      filtered[t] = true;
      for (uint32_t w = 0; w < len[axis]; w += step[axis]) {
        std::array<uint32_t, 3> c{lo[3 * side], lo[3 * side + 1], lo[3 * side + 2]};
        c[axis - 3 * side] = w;
        const uint64_t part = pyramid6_[side].Block(level, c);
        const bool ok =
            side == 0
                ? BlocksMayCollide(pyramid6_[0], level, part, pyramid_[1], level, whole, &hint[1])
                : BlocksMayCollide(pyramid_[0], level, whole, pyramid6_[1], level, part, &hint[1]);
        if (ok) may[t] |= uint64_t{1} << (w / step[axis]);
      }
    }
  }
  for (uint32_t u = 0; u < len[s0]; u += step[s0]) {
    if (filtered[0] && ((may[0] >> (u / step[s0])) & 1u) == 0) continue;
    for (uint32_t v = 0; v < (s1 >= 0 ? len[s1] : 1u); v += (s1 >= 0 ? step[s1] : 1u)) {
      if (filtered[1] && ((may[1] >> (v / step[s1])) & 1u) == 0) continue;
      uint32_t corner[6];
      for (int j = 0; j < 6; ++j) corner[j] = lo[j];
      corner[s0] = u;
      if (s1 >= 0) corner[s1] = v;
      cells6.codes.clear();
      cells6.levels.clear();
      cells6.ids.clear();
      Sample6(space6_.key.Encode(corner), level, &cells6, hint);
      // Rasterise: every cell of every colliding 6D node sets its bit.
      for (size_t k = 0; k < cells6.size(); ++k) {
        uint32_t c6[6];
        space6_.key.Decode(cells6.codes[k], c6);
        if (cells6.levels[k] == 0) {
          // One cell (most nodes): the odometer below for sizes of 1.
          uint32_t key[kMaxMortonAxes];
          for (int j = 0; j < space_.key_count; ++j) key[j] = c6[space_.key_axes[j]];
          uint64_t* w = &raster[(space_.key.Encode(key) - code) * words];
          const uint32_t bit = s1 >= 0 ? c6[s0] * n1 + c6[s1] : c6[s0];
          w[bit >> 6] |= uint64_t{1} << (bit & 63);
          continue;
        }
        std::array<uint32_t, 6> size{};
        for (int j = 0; j < 6; ++j) {
          size[j] = std::min<uint32_t>(space6_.axis_cells[j], 1u << cells6.levels[k]);
        }
        // Key cells of the node (odometer over the key axes).
        std::array<uint32_t, 6> off{};
        while (true) {
          uint32_t key[kMaxMortonAxes];
          for (int j = 0; j < space_.key_count; ++j) {
            const int ax = space_.key_axes[j];
            key[j] = c6[ax] + off[ax];
          }
          uint64_t* w = &raster[(space_.key.Encode(key) - code) * words];
          for (uint32_t a = 0; a < size[s0]; ++a) {
            for (uint32_t b = 0; b < (s1 >= 0 ? size[s1] : 1u); ++b) {
              const uint32_t bit = s1 >= 0 ? (c6[s0] + a) * n1 + (c6[s1] + b) : c6[s0] + a;
              w[bit >> 6] |= uint64_t{1} << (bit & 63);
            }
          }
          int j = 0;
          for (; j < space_.key_count; ++j) {
            const int ax = space_.key_axes[j];
            if (++off[ax] < size[ax]) break;
            off[ax] = 0;
          }
          if (j == space_.key_count) break;
        }
      }
    }
  }
  const Visit v = VisitRaster(level, code, code, raster.data(), out);
  if (v.uniform && v.id != kEmptyPayload) out->Push(code, static_cast<uint8_t>(level), v.id);
}

}  // namespace ctab
