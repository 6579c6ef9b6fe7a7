#include "builder/sample/colliding_cells.h"

#include <omp.h>

#include <algorithm>

#include "builder/sample/brute_force.h"
#include "builder/sample/robot_cells.h"
#include "builder/swept/core_bodies.h"
#include "common/model/sat.h"

namespace ctab {
namespace {

Aabb Padded(const Aabb& box) {
  Aabb out = box;
  out.lo.array() -= kCullPad;
  out.hi.array() += kCullPad;
  return out;
}

// Calls fn(c6) for every 6D cell (stored coordinates) node k of `t` holds.
template <typename Fn>
void ForEachCellOfNode(const PairSpace& s, const PairTable& t, size_t k, Fn&& fn) {
  const uint64_t span = uint64_t{1} << s.key.span_bits(t.levels[k]);
  const uint64_t words = (uint64_t{t.slice_rows} * t.slice_cols + 63) / 64;
  for (uint64_t i = 0; i < span; ++i) {
    uint32_t key[kMaxMortonAxes];
    s.key.DecodePortable(t.codes[k] + i, key);
    uint32_t c6[6] = {0, 0, 0, 0, 0, 0};
    for (int j = 0; j < s.key_count; ++j) c6[s.key_axes[j]] = key[j];
    if (s.layout == Layout::k6D) {
      fn(c6);
    } else if (s.layout == Layout::k5D) {
      for (uint32_t iv = t.interval_offsets[k]; iv < t.interval_offsets[k + 1]; ++iv) {
        for (uint32_t v = t.intervals[iv].first; v <= t.intervals[iv].last; ++v) {
          c6[s.split[0]] = v;
          fn(c6);
        }
      }
    } else {
      const uint64_t* w = &t.slice_words[uint64_t{t.slice_of_node[k]} * words];
      for (uint32_t r = 0; r < t.slice_rows; ++r) {
        for (uint32_t col = 0; col < t.slice_cols; ++col) {
          const uint64_t bit = uint64_t{r} * t.slice_cols + col;
          if (!((w[bit / 64] >> (bit % 64)) & 1u)) continue;
          c6[s.split[0]] = r;
          c6[s.split[1]] = col;
          fn(c6);
        }
      }
    }
  }
}

}  // namespace

RobotCores RobotCores::Compute(const DeltaRobot& robot, const std::array<uint32_t, 3>& grid,
                               int threads) {
  RobotCores out;
  out.grid_ = grid;
  const uint64_t n = uint64_t{grid[0]} * grid[1] * grid[2];
  std::vector<BodySet> per(n);
  out.moving_.resize(n);
  const int t = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 64) num_threads(t)
  for (int64_t c = 0; c < static_cast<int64_t>(n); ++c) {
    const std::array<uint32_t, 3> idx = {static_cast<uint32_t>(c / (uint64_t{grid[1]} * grid[2])),
                                         static_cast<uint32_t>((c / grid[2]) % grid[1]),
                                         static_cast<uint32_t>(c % grid[2])};
    const TcpBox box = GridCellBox(robot.config(), grid, idx);
    CoreBodies(robot, box, &per[c]);
    MovingBodies(robot, box, &out.moving_[c]);
  }
  out.begin_.assign(n + 1, 0);
  out.cell_aabbs_.resize(n);
  for (uint64_t c = 0; c < n; ++c) {
    Aabb cell;
    for (int j = 0; j < per[c].count; ++j) {
      out.cores_.push_back(per[c].body[j]);
      out.core_aabbs_.push_back(Padded(BoundsOf(per[c].body[j])));
      cell.Extend(out.core_aabbs_.back());
    }
    out.cell_aabbs_[c] = cell;
    out.begin_[c + 1] = out.cores_.size();
  }
  return out;
}

bool CoresCollide(const RobotCores& a, uint64_t ca, const RobotCores& b, uint64_t cb) {
  const int na = a.count(ca), nb = b.count(cb);
  if (na == 0 || nb == 0 || !a.aabb(ca).Overlaps(b.aabb(cb))) return false;
  const Obb* oa = a.cores(ca);
  const Obb* ob = b.cores(cb);
  const Aabb* ba = a.core_aabbs(ca);
  const Aabb* bb = b.core_aabbs(cb);
  for (int i = 0; i < na; ++i) {
    for (int j = 0; j < nb; ++j) {
      if (ba[i].Overlaps(bb[j]) && ObbOverlap(oa[i], ob[j])) return true;
    }
  }
  return false;
}

bool MovingBodiesCollide(const RobotCores& a, uint64_t ca, const RobotCores& b, uint64_t cb) {
  const MovingBodySet& ma = a.moving(ca);
  const MovingBodySet& mb = b.moving(cb);
  for (int i = 0; i < ma.count; ++i) {
    for (int j = 0; j < mb.count; ++j) {
      if (OverlapEverywhere(ma.body[i], mb.body[j])) return true;
    }
  }
  return false;
}

bool CellCollidesEverywhere(const RobotCores& a, uint64_t ca, const RobotCores& b, uint64_t cb) {
  return CoresCollide(a, ca, b, cb) || MovingBodiesCollide(a, ca, b, cb);
}

std::vector<uint64_t> CollidingCells(const PairSpace& space, const PairTable& not_free,
                                     const RobotCores& a, const RobotCores& b, int threads) {
  const size_t nodes = not_free.codes.size();
  std::vector<std::vector<uint64_t>> per(nodes);
  const uint32_t ny = a.grid()[1];
  const int t = threads > 0 ? threads : omp_get_max_threads();
  {
#pragma omp parallel for schedule(dynamic, 16) num_threads(t)
    for (int64_t k = 0; k < static_cast<int64_t>(nodes); ++k) {
      ForEachCellOfNode(space, not_free, static_cast<size_t>(k), [&](const uint32_t* c) {
        if (!CellCollidesEverywhere(a, a.Index(c[0], c[1], c[2]), b, b.Index(c[3], c[4], c[5]))) {
          return;
        }
        // A folded stored cell answers for its mirror too: prove both.
        if (space.folded &&
            !CellCollidesEverywhere(a, a.Index(c[0], ny - 1 - c[1], c[2]), b,
                                    b.Index(c[3], ny - 1 - c[4], c[5]))) {
          return;
        }
        per[k].push_back(Linear6(space, c));
      });
    }
  }
  std::vector<uint64_t> out;
  for (auto& v : per) out.insert(out.end(), v.begin(), v.end());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace ctab
