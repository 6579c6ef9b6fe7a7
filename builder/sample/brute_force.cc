#include "builder/sample/brute_force.h"

#include <omp.h>

#include <algorithm>
#include <map>

#include "common/model/sat.h"

namespace ctab {

uint64_t Linear6(const PairSpace& space, const uint32_t* c6) {
  uint64_t i = 0;
  for (int j = 0; j < 6; ++j) i = i * space.axis_cells[j] + c6[j];
  return i;
}

void Unlinear6(const PairSpace& space, uint64_t linear, uint32_t* c6) {
  for (int j = 5; j >= 0; --j) {
    c6[j] = static_cast<uint32_t>(linear % space.axis_cells[j]);
    linear /= space.axis_cells[j];
  }
}

bool BruteForceCellCollides(const RobotCells& a, const RobotCells& b, const uint32_t* c6) {
  const uint64_t ca = a.Index(c6[0], c6[1], c6[2]);
  const uint64_t cb = b.Index(c6[3], c6[4], c6[5]);
  bool hit = false;
  // Deliberately no early exit and no bounding-volume test: the reference
  // runs every SAT.
  for (int i = 0; i < a.body_count(); ++i) {
    for (int j = 0; j < b.body_count(); ++j) hit |= ObbOverlap(a.body(ca, i), b.body(cb, j));
  }
  return hit;
}

std::vector<uint64_t> BruteForceColliding(const PairSpace& space, const RobotCells& a,
                                          const RobotCells& b, int threads, uint32_t a_first,
                                          uint32_t a_count) {
  const auto& n = space.axis_cells;
  const uint32_t x_end = std::min<uint64_t>(n[0], uint64_t{a_first} + a_count);
  const int64_t a_cells = static_cast<int64_t>(x_end - std::min(a_first, x_end)) * n[1] * n[2];
  std::vector<std::vector<uint64_t>> per(a_cells);
  const int t = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(t)
  for (int64_t i = 0; i < a_cells; ++i) {
    uint32_t c6[6];
    c6[0] = a_first + static_cast<uint32_t>(i / (uint64_t{n[1]} * n[2]));
    c6[1] = static_cast<uint32_t>((i / n[2]) % n[1]);
    c6[2] = static_cast<uint32_t>(i % n[2]);
    for (c6[3] = 0; c6[3] < n[3]; ++c6[3]) {
      for (c6[4] = 0; c6[4] < n[4]; ++c6[4]) {
        for (c6[5] = 0; c6[5] < n[5]; ++c6[5]) {
          if (BruteForceCellCollides(a, b, c6)) per[i].push_back(Linear6(space, c6));
        }
      }
    }
  }
  std::vector<uint64_t> out;
  for (auto& v : per) out.insert(out.end(), v.begin(), v.end());
  std::sort(out.begin(), out.end());
  return out;
}

uint64_t BruteForceCountInNode(const PairSpace& space, const RobotCells& a, const RobotCells& b,
                               uint64_t code, int level) {
  const uint64_t key_cells = uint64_t{1} << space.key.span_bits(level);
  uint64_t count = 0;
  for (uint64_t k = 0; k < key_cells; ++k) {
    uint32_t key[kMaxMortonAxes];
    space.key.DecodePortable(code + k, key);
    uint32_t c6[6] = {0, 0, 0, 0, 0, 0};
    for (int j = 0; j < space.key_count; ++j) c6[space.key_axes[j]] = key[j];
    for (uint32_t bit = 0; bit < space.payload_bits(); ++bit) {
      if (space.split_count >= 1) c6[space.split[0]] = space.split_count == 2 ? bit / space.cols() : bit;
      if (space.split_count == 2) c6[space.split[1]] = bit % space.cols();
      count += BruteForceCellCollides(a, b, c6);
    }
  }
  return count;
}

std::vector<uint8_t> BruteForceThreeValued(const PairSpace& space, const RobotCells& a,
                                           const RobotCells& b,
                                           const std::vector<CellWitnesses>& witnesses_a,
                                           const std::vector<CellWitnesses>& witnesses_b) {
  const auto& n = space.axis_cells;
  uint64_t total = 1;
  for (int j = 0; j < 6; ++j) total *= n[j];
  std::vector<uint8_t> out(total, 0);
  const uint32_t ny = a.grid()[1];
  auto cores_meet = [&](const uint32_t* c) {
    // Every core pair by the SAT and every moving-body pair: no bounding
    // volume, no early exit.
    const CellWitnesses& wa = witnesses_a[a.Index(c[0], c[1], c[2])];
    const CellWitnesses& wb = witnesses_b[b.Index(c[3], c[4], c[5])];
    bool hit = false;
    for (const Obb& x : wa.cores) {
      for (const Obb& y : wb.cores) hit |= ObbOverlap(x, y);
    }
    for (const MovingBox& x : wa.moving) {
      for (const MovingBox& y : wb.moving) hit |= OverlapEverywhere(x, y);
    }
    return hit;
  };
  for (uint64_t lin = 0; lin < total; ++lin) {
    uint32_t c6[6];
    Unlinear6(space, lin, c6);
    if (!BruteForceCellCollides(a, b, c6)) continue;
    bool colliding = cores_meet(c6);
    if (space.folded) {
      uint32_t m[6] = {c6[0], ny - 1 - c6[1], c6[2], c6[3], ny - 1 - c6[4], c6[5]};
      colliding = colliding && cores_meet(m);
    }
    out[lin] = colliding ? 2 : 1;
  }
  return out;
}

}  // namespace ctab
