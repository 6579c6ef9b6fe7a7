#include "builder/build/sampler.h"

#include <algorithm>
#include <vector>

#include "builder/model/sat.h"

namespace ctab {

PairSampler::PairSampler(const PairSpace& space, const RobotCells& a, const RobotCells& b)
    : space_(space), a_(a), b_(b) {
  pyramid_[0] = CullingPyramid(space, 0, a);
  pyramid_[1] = CullingPyramid(space, 1, b);
}

bool PairSampler::Overlaps(int level, const uint32_t* key_index) const {
  std::array<uint32_t, 6> c6{};
  for (int j = 0; j < space_.key_count; ++j) c6[space_.key_axes[j]] = key_index[j];
  return BlocksMayCollide(pyramid_[0], level, pyramid_[0].Block(level, {c6[0], c6[1], c6[2]}),
                          pyramid_[1], level, pyramid_[1].Block(level, {c6[3], c6[4], c6[5]}));
}

bool PairSampler::NodeMayCollide(uint64_t code, int level) const {
  uint32_t idx[kMaxMortonAxes];
  space_.key.Decode(code, idx);
  return Overlaps(level, idx);
}

bool PairSampler::RowMayCollide(int side0, const uint32_t* c6) const {
  // The row's fixed robot cell against the other robot's level-0 block
  // (its column along the second split axis), body pair by body pair.
  const uint32_t* own = &c6[3 * side0];
  const uint32_t* other = &c6[3 * (1 - side0)];
  const RobotCells& cells = side0 == 0 ? a_ : b_;
  const uint64_t c = cells.Index(own[0], own[1], own[2]);
  const CullingPyramid& p = pyramid_[1 - side0];
  const uint64_t block = p.Block(0, {other[0], other[1], other[2]});
  const Obb* ob = p.obbs(0, block);
  const Aabb* ab = p.aabbs(0, block);
  for (int i = 0; i < cells.body_count(); ++i) {
    for (int j = 0; j < p.body_count(); ++j) {
      if (cells.body_aabbs(c)[i].Overlaps(ab[j]) && ObbOverlap(cells.body(c, i), ob[j])) return true;
    }
  }
  return false;
}

void PairSampler::CellPayload(const uint32_t* key_index, uint64_t* words, int* hint) const {
  const uint32_t nw = space_.payload_words();
  std::fill(words, words + nw, 0);
  uint32_t c6[6] = {0, 0, 0, 0, 0, 0};
  for (int j = 0; j < space_.key_count; ++j) c6[space_.key_axes[j]] = key_index[j];
  if (space_.split_count == 0) {
    words[0] = Collides(c6, hint) ? 1u : 0u;
    return;
  }
  if (space_.split_count == 1) {
    const int s = space_.split[0];
    for (uint32_t i = 0; i < space_.axis_cells[s]; ++i) {
      c6[s] = i;
      if (Collides(c6, hint)) words[i >> 6] |= uint64_t{1} << (i & 63);
    }
    return;
  }
  const int s0 = space_.split[0];
  const int s1 = space_.split[1];
  const uint32_t rows = space_.axis_cells[s0];
  const uint32_t cols = space_.axis_cells[s1];
  // Row culling when the two split axes belong to different robots: a row
  // fixes the s0 robot's cell completely, and the other robot's level-0
  // pyramid block is exactly its column along s1.
  const int side0 = s0 / 3;
  const bool row_cull = side0 != s1 / 3;
  for (uint32_t r = 0; r < rows; ++r) {
    c6[s0] = r;
    if (row_cull && !RowMayCollide(side0, c6)) continue;
    for (uint32_t c = 0; c < cols; ++c) {
      c6[s1] = c;
      if (Collides(c6, hint)) {
        const uint32_t bit = r * cols + c;
        words[bit >> 6] |= uint64_t{1} << (bit & 63);
      }
    }
  }
}

PairSampler::Range PairSampler::SideRange(int side, int level, const uint32_t* c6) const {
  Range r;
  for (int t = 0; t < 3; ++t) {
    const int axis = 3 * side + t;
    bool is_split = false;
    for (int i = 0; i < space_.split_count; ++i) is_split |= space_.split[i] == axis;
    const uint32_t n = space_.axis_cells[axis];
    r.lo[t] = is_split ? 0u : c6[axis];
    r.len[t] = is_split ? n : std::min<uint32_t>(n, 1u << level);
  }
  return r;
}

namespace {

// Moves p to the nearest point of `box` with half extents scaled by f.
Eigen::Vector3d ClampInto(const Obb& box, double f, const Eigen::Vector3d& p) {
  Eigen::Vector3d q = box.axes.transpose() * (p - box.center);
  for (int k = 0; k < 3; ++k) q[k] = std::clamp(q[k], -f * box.half[k], f * box.half[k]);
  return box.center + box.axes * q;
}

// True if p lies in body k of every cell of the range (corners first, so a
// failing witness usually fails after a few checks).
bool InAllCells(const RobotCells& cells, const std::array<uint32_t, 3>& lo,
                const std::array<uint32_t, 3>& len, int k, const Eigen::Vector3d& p) {
  for (int corner = 0; corner < 8; ++corner) {
    const uint32_t x = lo[0] + ((corner & 1) ? len[0] - 1 : 0);
    const uint32_t y = lo[1] + ((corner & 2) ? len[1] - 1 : 0);
    const uint32_t z = lo[2] + ((corner & 4) ? len[2] - 1 : 0);
    if (!cells.body(cells.Index(x, y, z), k).Contains(p, -kWitnessMargin)) return false;
  }
  for (uint32_t x = lo[0]; x < lo[0] + len[0]; ++x) {
    for (uint32_t y = lo[1]; y < lo[1] + len[1]; ++y) {
      for (uint32_t z = lo[2]; z < lo[2] + len[2]; ++z) {
        if (!cells.body(cells.Index(x, y, z), k).Contains(p, -kWitnessMargin)) return false;
      }
    }
  }
  return true;
}

}  // namespace

bool PairSampler::NodeFull(int level, const uint32_t* key_index) const {
  uint32_t c6[6] = {0, 0, 0, 0, 0, 0};
  for (int j = 0; j < space_.key_count; ++j) c6[space_.key_axes[j]] = key_index[j];
  const Range ra = SideRange(0, level, c6);
  const Range rb = SideRange(1, level, c6);
  const uint64_t mid_a = a_.Index(ra.lo[0] + ra.len[0] / 2, ra.lo[1] + ra.len[1] / 2,
                                  ra.lo[2] + ra.len[2] / 2);
  const uint64_t mid_b = b_.Index(rb.lo[0] + rb.len[0] / 2, rb.lo[1] + rb.len[1] / 2,
                                  rb.lo[2] + rb.len[2] / 2);
  for (int i = 0; i < a_.body_count(); ++i) {
    const Obb& bi = a_.body(mid_a, i);
    for (int j = 0; j < b_.body_count(); ++j) {
      const Obb& bj = b_.body(mid_b, j);
      if (!a_.body_aabbs(mid_a)[i].Overlaps(b_.body_aabbs(mid_b)[j])) continue;
      // Alternating projections onto the two boxes shrunk to a core: a
      // point deep in both middle-cell bodies is likely inside the bodies
      // of the node's other cells too. Verified below, so the heuristic
      // only decides speed, never the answer. Core size 0.6: measured on
      // two_delta at 16 per axis, it finds 90 % of the full level-1 nodes
      // that {0.6, 0.3} together find, at half the cost.
      constexpr double kCores[1] = {0.6};
      constexpr int kIterations = 6;
      bool found = false;
      Eigen::Vector3d p;
      for (double core : kCores) {
        p = 0.5 * (bi.center + bj.center);
        for (int it = 0; it < kIterations; ++it) p = ClampInto(bj, core, ClampInto(bi, core, p));
        if (bi.Contains(p, -kWitnessMargin) && bj.Contains(p, -kWitnessMargin) &&
            InAllCells(a_, ra.lo, ra.len, i, p) && InAllCells(b_, rb.lo, rb.len, j, p)) {
          found = true;
          break;
        }
      }
      if (found) return true;
    }
  }
  return false;
}

PairSampler::Visit PairSampler::VisitNode(int level, uint64_t code, const uint32_t* key_index,
                                          NodeList* out, uint64_t* scratch, int* hint) const {
  // (A 6D key cell's payload is its cell test: no separate node test.)
  const bool cell_is_node = level == 0 && space_.split_count == 0;
  if (!cell_is_node && !Overlaps(level, key_index)) return {true, kEmptyPayload};
  if (!cell_is_node && NodeFull(level, key_index)) {
    std::fill(scratch, scratch + space_.payload_words(), 0);
    for (uint32_t bit = 0; bit < space_.payload_bits(); ++bit) {
      scratch[bit >> 6] |= uint64_t{1} << (bit & 63);
    }
    return {true, out->dict.Intern(scratch)};
  }
  if (level == 0) {
    CellPayload(key_index, scratch, hint);
    return {true, out->dict.Intern(scratch)};
  }
  const MortonSpace& key = space_.key;
  const int child_level = level - 1;
  const int cb = key.child_bits(child_level);
  const int shift = key.span_bits(child_level);
  // Axes that split at this level, in code order (axis 0 most significant).
  int split_axes[kMaxMortonAxes];
  int m = 0;
  for (int j = 0; j < key.axes(); ++j) {
    if (key.bits(j) > child_level) split_axes[m++] = j;
  }
  const uint32_t children = 1u << cb;
  bool uniform = true;
  uint32_t common = 0;
  uint32_t pushed = 0;
  uint32_t child_index[kMaxMortonAxes];
  // Mixed-level culling: each robot's child block against the other robot's
  // whole (parent-level) block. A node has at most 8 distinct child blocks
  // per robot, so 16 tests can drop many of its up to 64 children before
  // their own (both child-level) test.
  std::array<uint32_t, 6> p6{};
  for (int j = 0; j < space_.key_count; ++j) p6[space_.key_axes[j]] = key_index[j];
  const uint64_t parent_block[2] = {pyramid_[0].Block(level, {p6[0], p6[1], p6[2]}),
                                    pyramid_[1].Block(level, {p6[3], p6[4], p6[5]})};
  constexpr int kMaxChildBlocks = 8;  // 2^3: a robot has three axes
  uint64_t seen_block[2][kMaxChildBlocks];
  bool seen_ok[2][kMaxChildBlocks];
  int seen_count[2] = {0, 0};
  auto side_may_collide = [&](int side, const std::array<uint32_t, 6>& c6) {
    const uint64_t block = pyramid_[side].Block(child_level, {c6[3 * side], c6[3 * side + 1], c6[3 * side + 2]});
    for (int i = 0; i < seen_count[side]; ++i) {
      if (seen_block[side][i] == block) return seen_ok[side][i];
    }
    const bool ok = side == 0 ? BlocksMayCollide(pyramid_[0], child_level, block, pyramid_[1], level,
                                                 parent_block[1])
                              : BlocksMayCollide(pyramid_[0], level, parent_block[0], pyramid_[1],
                                                 child_level, block);
    if (seen_count[side] < kMaxChildBlocks) {
      seen_block[side][seen_count[side]] = block;
      seen_ok[side][seen_count[side]++] = ok;
    }
    return ok;
  };
  for (uint32_t c = 0; c < children; ++c) {
    for (int j = 0; j < key.axes(); ++j) child_index[j] = key_index[j];
    for (int p = 0; p < m; ++p) {
      const uint32_t bit = (c >> (m - 1 - p)) & 1u;
      child_index[split_axes[p]] |= bit << child_level;
    }
    const uint64_t child_code = code + (uint64_t{c} << shift);
    std::array<uint32_t, 6> c6{};
    for (int j = 0; j < space_.key_count; ++j) c6[space_.key_axes[j]] = child_index[j];
    const Visit v = side_may_collide(0, c6) && side_may_collide(1, c6)
                        ? VisitNode(child_level, child_code, child_index, out, scratch, hint)
                        : Visit{true, kEmptyPayload};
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

void PairSampler::SampleNode(uint64_t code, int level, NodeList* out) const {
  uint32_t idx[kMaxMortonAxes];
  space_.key.Decode(code, idx);
  std::vector<uint64_t> scratch(space_.payload_words());
  int hint = -1;
  const Visit v = VisitNode(level, code, idx, out, scratch.data(), &hint);
  if (v.uniform && v.id != kEmptyPayload) out->Push(code, static_cast<uint8_t>(level), v.id);
}

}  // namespace ctab
