// Property tests of the moving bodies (builder/swept/moving_bodies.cc):
// the body the model computes at every sampled TCP of a cell lies within
// the moving box's bounds (coordinates often snapped to the cell's edges,
// where extremes live); a 6D cell whose moving bodies are proven to overlap
// everywhere collides at every sampled configuration in the exact check;
// negative controls show both checks bite (bounds halved escape, a proof
// with the motion bounds dropped claims cells that do not collide).
#include "builder/swept/moving_bodies.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "builder/config/cell_config.h"
#include "common/grid.h"
#include "common/model/delta_robot.h"
#include "common/model/sat.h"
#include "tests/builder/build_test_util.h"

namespace ctab {
namespace {


struct Tally {
  uint64_t bodies = 0, checks = 0, violations = 0;
};

// `scale` multiplies every deviation bound before the check (1: as built;
// below 1: a negative control).
Tally CheckBounds(const CellConfig& config, int cells, int points, double scale, uint64_t seed) {
  Tally t;
  std::mt19937_64 rng(seed);
  for (const RobotConfig& rc : config.robots) {
    const DeltaRobot robot(rc);
    for (int c = 0; c < cells; ++c) {
      const std::array<uint32_t, 3> index = testing::RandomGridCell(config, rng);
      MovingBodySet moving;
      MovingBodies(robot, GridCellBox(rc, config.grid, index), &moving);
      t.bodies += moving.count;
      for (int s = 0; s < points; ++s) {
        BodySet bodies;
        if (!robot.Bodies(testing::RandomTcpInCell(rc, config.grid, index, rng), &bodies)) continue;
        for (int j = 0; j < moving.count; ++j) {
          const MovingBox& m = moving.body[j];
          const Obb& b = bodies.body[moving.body_of[j]];
          ++t.checks;
          bool ok = (b.center - m.center).norm() <= scale * m.center_dev;
          for (int k = 0; k < 3; ++k) {
            ok = ok && (b.axes.col(k) - m.axes.col(k)).norm() <= scale * m.axis_dev[k] &&
                 b.half[k] >= m.half_lo[k] && b.half[k] <= m.half_hi[k];
          }
          if (!ok) ++t.violations;
        }
      }
    }
  }
  return t;
}

TEST(MovingBodiesTest, ComputedBodiesStayWithinTheBounds) {
  for (const char* name : {"two_delta", "three_delta_line"}) {
    for (uint32_t n : {16u, 32u}) {
      const CellConfig config = testing::LoadConfig(name, {n, n, n});
      const Tally t = CheckBounds(config, 200, 100, 1.0, n);
      EXPECT_GT(t.bodies, 200u * 3) << name << " " << n;  // arms have bounds almost everywhere
      EXPECT_GT(t.checks, 50000u);
      EXPECT_EQ(t.violations, 0u) << name << " " << n << ": of " << t.checks;
    }
  }
}

TEST(MovingBodiesTest, NegativeControlHalvedBoundsAreCaught) {
  const CellConfig config = testing::LoadConfig("two_delta", {16, 16, 16});
  EXPECT_GT(CheckBounds(config, 100, 100, 0.5, 3).violations, 0u);
}

struct ProofTally {
  uint64_t tried = 0, proven = 0, samples = 0, free_samples = 0;
};

// Random 6D cells of pair (0, 1) whose centre configuration collides; for
// each, whether some body pair is proven (OverlapEverywhere on `a`, `b` as
// returned by `weaken`), and the exact check at `points` random
// configurations of every proven cell.
template <typename Weaken>
ProofTally CheckProofs(const CellConfig& config, int cells, int points, uint64_t seed,
                       Weaken weaken) {
  ProofTally t;
  std::mt19937_64 rng(seed);
  const DeltaRobot ra(config.robots[0]), rb(config.robots[1]);
  int attempts = 0;
  while (t.tried < static_cast<uint64_t>(cells) && ++attempts < 400 * cells) {
    const std::array<uint32_t, 3> ia = testing::RandomGridCell(config, rng);
    const std::array<uint32_t, 3> ib = testing::RandomGridCell(config, rng);
    const TcpBox ba = GridCellBox(ra.config(), config.grid, ia);
    const TcpBox bb = GridCellBox(rb.config(), config.grid, ib);
    BodySet xa, xb;
    if (!ra.Bodies(0.5 * (ba.lo + ba.hi), &xa) || !rb.Bodies(0.5 * (bb.lo + bb.hi), &xb)) continue;
    bool centre_hits = false;
    for (int i = 0; i < xa.count; ++i) {
      for (int j = 0; j < xb.count; ++j) centre_hits |= ObbOverlap(xa.body[i], xb.body[j]);
    }
    if (!centre_hits) continue;
    ++t.tried;
    MovingBodySet ma, mb;
    MovingBodies(ra, ba, &ma);
    MovingBodies(rb, bb, &mb);
    bool proven = false;
    for (int i = 0; i < ma.count && !proven; ++i) {
      for (int j = 0; j < mb.count && !proven; ++j) {
        proven = OverlapEverywhere(weaken(ma.body[i]), weaken(mb.body[j]));
      }
    }
    if (!proven) continue;
    ++t.proven;
    for (int s = 0; s < points; ++s) {
      BodySet pa, pb;
      if (!ra.Bodies(testing::RandomTcpInCell(ra.config(), config.grid, ia, rng), &pa) ||
          !rb.Bodies(testing::RandomTcpInCell(rb.config(), config.grid, ib, rng), &pb)) {
        continue;
      }
      ++t.samples;
      bool hit = false;
      for (int i = 0; i < pa.count; ++i) {
        for (int j = 0; j < pb.count; ++j) hit |= ObbOverlap(pa.body[i], pb.body[j]);
      }
      if (!hit) ++t.free_samples;
    }
  }
  return t;
}

TEST(MovingBodiesTest, ProvenCellsCollideEverywhere) {
  // Proofs need cells small against the arms' 2.4 cm thickness: few at 32
  // per axis, many at 128 (printed).
  const std::pair<const char*, uint32_t> cases[] = {
      {"two_delta", 64}, {"two_delta", 128}, {"three_delta_line", 32}, {"three_delta_line", 64}};
  for (const auto& [name, n] : cases) {
    {
      const CellConfig config = testing::LoadConfig(name, {n, n, n});
      const ProofTally t = CheckProofs(config, 300, 100, 11 + n, [](const MovingBox& m) { return m; });
      std::printf("%s at %u per axis: %llu of %llu cells whose centre collides proven\n", name, n,
                  static_cast<unsigned long long>(t.proven),
                  static_cast<unsigned long long>(t.tried));
      EXPECT_GT(t.proven, 0u) << name << " " << n << ": the test would prove nothing";
      EXPECT_EQ(t.free_samples, 0u) << name << " " << n << ": of " << t.samples;
    }
  }
}

TEST(MovingBodiesTest, NegativeControlAProofWithoutMotionIsCaught) {
  // Dropping the motion bounds proves cells merely because their centre
  // configuration collides: sampling must find free configurations there.
  const CellConfig config = testing::LoadConfig("two_delta", {64, 64, 64});
  const ProofTally t = CheckProofs(config, 300, 100, 5, [](MovingBox m) {
    m.center_dev = 0;
    m.axis_dev.setZero();
    return m;
  });
  ASSERT_GT(t.proven, 0u);
  EXPECT_GT(t.free_samples, 0u);
}

TEST(MovingBodiesTest, WithoutMotionTheProofIsTheBoxTest) {
  // Moving boxes that do not move: proven overlap implies ObbOverlap, and
  // deep overlaps (boxes still overlapping when shrunk by 1 mm) are proven.
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0), h(0.01, 0.5);
  int deep = 0, deep_proven = 0;
  for (int s = 0; s < 20000; ++s) {
    MovingBox a, b;
    for (MovingBox* m : {&a, &b}) {
      const Eigen::Quaterniond q(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized());
      m->axes = q.toRotationMatrix();
      m->center = Eigen::Vector3d(0.6 * u(rng), 0.6 * u(rng), 0.6 * u(rng));
      m->half_lo = Eigen::Vector3d(h(rng), h(rng), h(rng));
      m->half_hi = m->half_lo;
      m->SetReach();
    }
    const Obb oa{a.center, a.axes, a.half_lo}, ob{b.center, b.axes, b.half_lo};
    const bool proven = OverlapEverywhere(a, b);
    if (proven) {
      EXPECT_TRUE(ObbOverlap(oa, ob));
    }
    Obb sa = oa, sb = ob;
    sa.half.array() -= 1e-3;
    sb.half.array() -= 1e-3;
    if ((sa.half.array() > 0).all() && (sb.half.array() > 0).all() && ObbOverlap(sa, sb)) {
      ++deep;
      deep_proven += proven;
    }
  }
  ASSERT_GT(deep, 1000);
  EXPECT_EQ(deep_proven, deep);
}

}  // namespace
}  // namespace ctab
