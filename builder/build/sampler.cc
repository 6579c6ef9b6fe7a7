#include "builder/build/sampler.h"

#include <algorithm>
#include <vector>

namespace ctab {

PairSampler::PairSampler(const PairSpace& space, const RobotCells& a, const RobotCells& b)
    : space_(space), a_(a), b_(b) {
  pyramid_[0] = CullingPyramid(space, 0, a);
  pyramid_[1] = CullingPyramid(space, 1, b);
}

bool PairSampler::Overlaps(int level, const uint32_t* key_index) const {
  std::array<uint32_t, 6> c6{};
  for (int j = 0; j < space_.key_count; ++j) c6[space_.key_axes[j]] = key_index[j];
  const Aabb& box_a = pyramid_[0].At(level, {c6[0], c6[1], c6[2]});
  const Aabb& box_b = pyramid_[1].At(level, {c6[3], c6[4], c6[5]});
  return box_a.Overlaps(box_b);
}

bool PairSampler::NodeMayCollide(uint64_t code, int level) const {
  uint32_t idx[kMaxMortonAxes];
  space_.key.Decode(code, idx);
  return Overlaps(level, idx);
}

void PairSampler::CellPayload(const uint32_t* key_index, uint64_t* words) const {
  const uint32_t nw = space_.payload_words();
  std::fill(words, words + nw, 0);
  uint32_t c6[6] = {0, 0, 0, 0, 0, 0};
  for (int j = 0; j < space_.key_count; ++j) c6[space_.key_axes[j]] = key_index[j];
  if (space_.split_count == 0) {
    words[0] = Collides(c6) ? 1u : 0u;
    return;
  }
  if (space_.split_count == 1) {
    const int s = space_.split[0];
    for (uint32_t i = 0; i < space_.axis_cells[s]; ++i) {
      c6[s] = i;
      if (Collides(c6)) words[i >> 6] |= uint64_t{1} << (i & 63);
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
    if (row_cull) {
      const uint32_t* own = &c6[3 * side0];
      const RobotCells& cells = side0 == 0 ? a_ : b_;
      const Aabb& fixed = cells.aabb(cells.Index(own[0], own[1], own[2]));
      const uint32_t* other = &c6[3 * (1 - side0)];
      const Aabb& column = pyramid_[1 - side0].At(0, {other[0], other[1], other[2]});
      if (!fixed.Overlaps(column)) continue;
    }
    for (uint32_t c = 0; c < cols; ++c) {
      c6[s1] = c;
      if (Collides(c6)) {
        const uint32_t bit = r * cols + c;
        words[bit >> 6] |= uint64_t{1} << (bit & 63);
      }
    }
  }
}

PairSampler::Visit PairSampler::VisitNode(int level, uint64_t code, const uint32_t* key_index,
                                          NodeList* out, uint64_t* scratch) const {
  if (!Overlaps(level, key_index)) return {true, kEmptyPayload};
  if (level == 0) {
    CellPayload(key_index, scratch);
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
  for (uint32_t c = 0; c < children; ++c) {
    for (int j = 0; j < key.axes(); ++j) child_index[j] = key_index[j];
    for (int p = 0; p < m; ++p) {
      const uint32_t bit = (c >> (m - 1 - p)) & 1u;
      child_index[split_axes[p]] |= bit << child_level;
    }
    const uint64_t child_code = code + (uint64_t{c} << shift);
    const Visit v = VisitNode(child_level, child_code, child_index, out, scratch);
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
  const Visit v = VisitNode(level, code, idx, out, scratch.data());
  if (v.uniform && v.id != kEmptyPayload) out->Push(code, static_cast<uint8_t>(level), v.id);
}

}  // namespace ctab
