#include "builder/sample/culling_pyramid.h"

#include <algorithm>
#include <cmath>

#include "builder/sample/fast_sat.h"

namespace ctab {

namespace {

// Grows `lo`/`hi` (extents along the columns of `axes`) to cover `box`,
// using the box's exact support function along each axis.
void Cover(const Eigen::Matrix3d& axes, const Obb& box, Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  for (int m = 0; m < 3; ++m) {
    const Eigen::Vector3d u = axes.col(m);
    const double c = box.center.dot(u);
    double r = 0;
    for (int k = 0; k < 3; ++k) r += box.half[k] * std::abs(box.axes.col(k).dot(u));
    (*lo)[m] = std::min((*lo)[m], c - r);
    (*hi)[m] = std::max((*hi)[m], c + r);
  }
}

// The OBB with `axes` spanning [lo, hi] along them, padded by kCullPad plus
// a relative term for the rounding of the projections (coordinates O(1 m)).
Obb FromExtents(const Eigen::Matrix3d& axes, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Obb box;
  box.axes = axes;
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  box.center = axes * mid;
  box.half = (0.5 * (hi - lo)).array() + kCullPad;
  return box;
}

}  // namespace

CullingPyramid::CullingPyramid(const PairSpace& space, int side, const RobotCells& cells) {
  std::array<uint32_t, 3> n{};
  for (int t = 0; t < 3; ++t) {
    const int axis = 3 * side + t;
    n[t] = space.axis_cells[axis];
    key_[t] = true;
    for (int i = 0; i < space.split_count; ++i) key_[t] = key_[t] && space.split[i] != axis;
  }
  body_count_ = cells.body_count();
  const int nb = body_count_;
  const int top = space.key.max_level();
  levels_.resize(top + 1);
  const Eigen::Vector3d kHuge = Eigen::Vector3d::Constant(1e300);

  // Level 0: one block per key-axis cell, spanning the split axes.
  {
    Level& l0 = levels_[0];
    for (int t = 0; t < 3; ++t) l0.blocks[t] = key_[t] ? n[t] : 1u;
    const uint64_t count = uint64_t{l0.blocks[0]} * l0.blocks[1] * l0.blocks[2];
    l0.obbs.resize(count * nb);
    l0.aabbs.resize(count * nb);
    std::array<uint32_t, 3> span{};
    for (int t = 0; t < 3; ++t) span[t] = key_[t] ? 1u : n[t];
    for (uint32_t bx = 0; bx < l0.blocks[0]; ++bx) {
      for (uint32_t by = 0; by < l0.blocks[1]; ++by) {
        for (uint32_t bz = 0; bz < l0.blocks[2]; ++bz) {
          const uint64_t block = (uint64_t{bx} * l0.blocks[1] + by) * l0.blocks[2] + bz;
          const uint32_t x0 = key_[0] ? bx : 0, y0 = key_[1] ? by : 0, z0 = key_[2] ? bz : 0;
          for (int k = 0; k < nb; ++k) {
            const Eigen::Matrix3d axes = cells.body(cells.Index(x0, y0, z0), k).axes;
            Eigen::Vector3d lo = kHuge, hi = -kHuge;
            Aabb aabb;
            for (uint32_t x = x0; x < x0 + span[0]; ++x) {
              for (uint32_t y = y0; y < y0 + span[1]; ++y) {
                for (uint32_t z = z0; z < z0 + span[2]; ++z) {
                  const uint64_t c = cells.Index(x, y, z);
                  Cover(axes, cells.body(c, k), &lo, &hi);
                  aabb.Extend(cells.body_aabbs(c)[k]);
                }
              }
            }
            l0.obbs[block * nb + k] = FromExtents(axes, lo, hi);
            l0.aabbs[block * nb + k] = aabb;
          }
        }
      }
    }
  }
  // Level l from level l - 1: halve the block count along key axes that
  // still have more than one block.
  for (int l = 1; l <= top; ++l) {
    const Level& prev = levels_[l - 1];
    Level& cur = levels_[l];
    std::array<uint32_t, 3> shrink{};
    for (int t = 0; t < 3; ++t) {
      shrink[t] = prev.blocks[t] > 1 ? 2u : 1u;
      cur.blocks[t] = prev.blocks[t] / shrink[t];
    }
    const uint64_t count = uint64_t{cur.blocks[0]} * cur.blocks[1] * cur.blocks[2];
    cur.obbs.resize(count * nb);
    cur.aabbs.resize(count * nb);
    for (uint32_t bx = 0; bx < cur.blocks[0]; ++bx) {
      for (uint32_t by = 0; by < cur.blocks[1]; ++by) {
        for (uint32_t bz = 0; bz < cur.blocks[2]; ++bz) {
          const uint64_t block = (uint64_t{bx} * cur.blocks[1] + by) * cur.blocks[2] + bz;
          const uint64_t first =
              (uint64_t{bx * shrink[0]} * prev.blocks[1] + by * shrink[1]) * prev.blocks[2] +
              bz * shrink[2];
          for (int k = 0; k < nb; ++k) {
            const Eigen::Matrix3d axes = prev.obbs[first * nb + k].axes;
            Eigen::Vector3d lo = kHuge, hi = -kHuge;
            Aabb aabb;
            for (uint32_t dx = 0; dx < shrink[0]; ++dx) {
              for (uint32_t dy = 0; dy < shrink[1]; ++dy) {
                for (uint32_t dz = 0; dz < shrink[2]; ++dz) {
                  const uint64_t child =
                      (uint64_t{bx * shrink[0] + dx} * prev.blocks[1] + by * shrink[1] + dy) *
                          prev.blocks[2] +
                      bz * shrink[2] + dz;
                  Cover(axes, prev.obbs[child * nb + k], &lo, &hi);
                  aabb.Extend(prev.aabbs[child * nb + k]);
                }
              }
            }
            cur.obbs[block * nb + k] = FromExtents(axes, lo, hi);
            cur.aabbs[block * nb + k] = aabb;
          }
        }
      }
    }
  }
}

bool BlocksMayCollide(const CullingPyramid& a, int level_a, uint64_t block_a,
                      const CullingPyramid& b, int level_b, uint64_t block_b, int* hint,
                      uint64_t allowed) {
  return AnyBodyPairOverlaps(a.obbs(level_a, block_a), a.aabbs(level_a, block_a), a.body_count(),
                             b.obbs(level_b, block_b), b.aabbs(level_b, block_b), b.body_count(),
                             nullptr, hint, allowed);
}

uint64_t BlockPairsMayCollide(const CullingPyramid& a, int level_a, uint64_t block_a,
                              const CullingPyramid& b, int level_b, uint64_t block_b,
                              uint64_t allowed) {
  return OverlappingPairs(a.obbs(level_a, block_a), a.aabbs(level_a, block_a), a.body_count(),
                          b.obbs(level_b, block_b), b.aabbs(level_b, block_b), b.body_count(),
                          allowed);
}

}  // namespace ctab
