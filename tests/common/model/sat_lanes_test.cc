// The SAT lanes (common/model/sat_lanes.h) against the scalar tests they
// reproduce, the AABB pre-test (pretest.h) and ObbOverlapWithEpsilon
// (sat.cc, itself held to FCL by sat_fcl_test): the same decision for
// every pair, on every path (SSE2, AVX, the dispatching entry point), with
// and without the pre-test, over millions of pairs of random boxes, boxes
// bisected to within an ulp of touching or of the pre-test's limit (so
// that the decisive comparison sits on its rounding edge), boxes with
// equal, permuted or nearly parallel axes (the edge axes degenerate), flat,
// needle and point boxes, the model's own arm and tool bodies, and
// non-finite and extreme values; in batches of every size. The terms the
// tests read (R, T, the slack, the reaches, the gap) are also compared bit
// for bit with the scalar code's. Controls run the comparison on lanes
// with one operation altered and must see differences.
#include "common/model/sat_lanes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "common/model/delta_robot.h"
#include "common/model/obb.h"
#include "common/model/pretest.h"
#include "common/model/sat.h"
#include "common/model/sat_lanes_kernel.h"
#include "model_test_util.h"

namespace ctab {
namespace {

struct Pair {
  Obb a, b;
};
// ObbOverlapLanes reads an Obb as its 15 doubles in a row (sat_lanes.h).
static_assert(sizeof(Obb) == 15 * sizeof(double));

// Lanes whose closed-box test is >= instead of >: touching pairs (which
// the bisected family reaches exactly when the epsilons are zero) become
// "apart".
struct GreaterEqual : sat_lanes::Sse2 {
  static unsigned GtMask(T a, T b) {
    return static_cast<unsigned>(_mm_movemask_pd(_mm_cmpge_pd(a, b)));
  }
};

// Lanes whose sums are one ulp off whenever their last bit is set (about
// half of them): what a sum taken in another order does to some sums.
struct LastBit : sat_lanes::Sse2 {
  static T Add(T a, T b) {
    const T s = _mm_add_pd(a, b);
    const __m128i bits = _mm_castpd_si128(s);
    const __m128i odd = _mm_and_si128(bits, _mm_set1_epi64x(1));
    return _mm_castsi128_pd(_mm_add_epi64(bits, odd));
  }
};

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  q.normalize();
  return q.toRotationMatrix();
}

// A rotation by `angle` about a random axis.
Eigen::Matrix3d SmallRotation(std::mt19937_64& rng, double angle) {
  std::normal_distribution<double> normal;
  Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
  axis.normalize();
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

Eigen::Vector3d RandomHalf(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::Vector3d h;
  for (int k = 0; k < 3; ++k) {
    h[k] = 0.5 * unit(rng);
    if (rng() % 8 == 0) h[k] = 0.0;  // flat, needle and point boxes
  }
  return h;
}

// The scalar decision the lanes reproduce: the pre-test if aabb_apart is
// kAabbApart (AabbsApart's limit), none if it is +infinity; then the SAT.
bool Scalar(const Obb& a, const Obb& b, double r_eps, double t_eps, double aabb_apart) {
  if (aabb_apart == kAabbApart && AabbsApart(a, AabbReach(a), b, AabbReach(b))) return false;
  return ObbOverlapWithEpsilon(a, b, r_eps, t_eps);
}

constexpr double kNoPretest = std::numeric_limits<double>::infinity();

// Moves b along `dir` from a's centre until `meet` is on its edge: the last
// offset where it says overlap and the first where it says apart (adjacent
// within an ulp after enough halvings); adds both pairs.
template <class Meet>
void AddBisected(const Obb& a, Obb b, const Eigen::Vector3d& dir, Meet meet,
                 std::vector<Pair>* out) {
  double in = 0.0, apart = 4.0;
  auto place = [&](double t) {
    b.center = a.center + t * dir;
    return meet(a, b);
  };
  if (!place(in) || place(apart)) return;
  for (int it = 0; it < 80 && std::nextafter(in, apart) != apart; ++it) {
    const double mid = 0.5 * (in + apart);
    (place(mid) ? in : apart) = mid;
  }
  place(in);
  out->push_back({a, b});
  place(apart);
  out->push_back({a, b});
}

// The families of the header, `count` pairs of each kind (about; the
// bisected ones give two per draw), for the scalar test at these epsilons.
std::vector<Pair> MakePairs(size_t count, uint64_t seed, double r_eps, double t_eps) {
  auto sat = [&](const Obb& a, const Obb& b) { return ObbOverlapWithEpsilon(a, b, r_eps, t_eps); };
  auto model = [&](const Obb& a, const Obb& b) { return Scalar(a, b, r_eps, t_eps, kAabbApart); };
  auto aabbs = [](const Obb& a, const Obb& b) {
    return !AabbsApart(a, AabbReach(a), b, AabbReach(b));
  };
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  std::vector<Pair> out;
  auto random_box = [&] {
    Obb box;
    box.axes = RandomRotation(rng);
    for (int k = 0; k < 3; ++k) box.center[k] = 2.0 * unit(rng) - 1.0;
    box.half = RandomHalf(rng);
    return box;
  };
  auto direction = [&] {
    Eigen::Vector3d d(normal(rng), normal(rng), normal(rng));
    return Eigen::Vector3d(d.normalized());
  };
  // Axes of b related to a's: equal, a signed permutation of them (exactly
  // parallel edges), or turned by a tiny angle (nearly parallel).
  auto related_axes = [&](const Eigen::Matrix3d& axes) {
    Eigen::Matrix3d out_axes = axes;
    switch (rng() % 4) {
      case 0:
        break;
      case 1: {
        const int p = static_cast<int>(rng() % 3);
        out_axes.col(0) = axes.col(p);
        out_axes.col(1) = -axes.col((p + 1) % 3);
        out_axes.col(2) = out_axes.col(0).cross(out_axes.col(1));
        break;
      }
      default:
        out_axes = SmallRotation(rng, std::pow(10.0, -16.0 + 10.0 * unit(rng))) * axes;
        break;
    }
    return out_axes;
  };
  for (size_t s = 0; s < count; ++s) {
    // Random pairs, mostly apart or mostly overlapping by their scale.
    {
      Obb a = random_box(), b = random_box();
      const double scale = std::pow(10.0, -3.0 + 3.0 * unit(rng));
      b.center = a.center + scale * (b.center - a.center);
      out.push_back({a, b});
    }
    // Random pairs on the edge of touching.
    {
      const Obb a = random_box(), b = random_box();
      AddBisected(a, b, direction(), sat, &out);
      AddBisected(a, b, direction(), model, &out);
    }
    // Pairs on the edge of the pre-test, along a world axis and in any
    // direction; half of them axis-aligned, where the AABBs are the boxes
    // and a large SAT epsilon (1e-6) calls boxes 1e-9 apart overlapping, so
    // the pre-test decides.
    {
      Obb a = random_box(), b = random_box();
      if (rng() % 2) a.axes = b.axes = Eigen::Matrix3d::Identity();
      AddBisected(a, b, Eigen::Vector3d::Unit(static_cast<int>(rng() % 3)), aabbs, &out);
      AddBisected(a, b, direction(), aabbs, &out);
    }
    // Parallel and nearly parallel axes, on the edge of touching and random.
    {
      Obb a = random_box(), b = random_box();
      b.axes = related_axes(a.axes);
      if (rng() % 4 == 0) {
        // Along one of a's axes: face to face.
        const Eigen::Vector3d d = a.axes.col(static_cast<int>(rng() % 3));
        AddBisected(a, b, rng() % 2 ? d : Eigen::Vector3d(-d), sat, &out);
      } else {
        if (rng() % 2) {
          AddBisected(a, b, direction(), sat, &out);
        } else {
          AddBisected(a, b, direction(), model, &out);
        }
      }
      out.push_back({a, b});
    }
    // Axis-aligned boxes on a dyadic grid: exact arithmetic, so zero
    // epsilons meet touching exactly.
    {
      Obb a, b;
      for (int k = 0; k < 3; ++k) {
        a.center[k] = static_cast<double>(rng() % 16) / 8.0;
        b.center[k] = static_cast<double>(rng() % 16) / 8.0;
        a.half[k] = static_cast<double>(rng() % 8) / 8.0;
        b.half[k] = static_cast<double>(rng() % 8) / 8.0;
      }
      if (rng() % 2) b.axes = related_axes(Eigen::Matrix3d::Identity());
      out.push_back({a, b});
    }
  }
  // Non-finite and extreme values, each against a random box.
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double v : {nan, inf, -inf, 1e300, -1e300, 4.9e-324, -0.0, 0.0}) {
    for (int field = 0; field < 3; ++field) {
      for (int k = 0; k < 9; ++k) {
        Obb a = random_box();
        const Obb b = random_box();
        if (field == 0 && k < 3) a.center[k] = v;
        if (field == 1) a.axes.data()[k] = v;
        if (field == 2 && k < 3) a.half[k] = v;
        out.push_back({a, b});
        out.push_back({b, a});
      }
    }
  }
  return out;
}

// Pairs of the model's bodies: every body of one robot of each shipped
// config against every body of its pair partner, at random TCPs in the
// workspaces, and with the second TCP bisected towards the first until the
// pair's first overlapping body pair is on its edge.
std::vector<Pair> ModelPairs(size_t draws, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Pair> out;
  for (const std::string& name : testing::ShippedConfigNames()) {
    const CellConfig config = testing::LoadShipped(name);
    std::vector<DeltaRobot> robots;
    for (const RobotConfig& r : config.robots) robots.emplace_back(r);
    auto draw = [&](int r) {
      const WorkspaceBox& ws = robots[r].config().workspace;
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = ws.min[k] + (ws.max[k] - ws.min[k]) * unit(rng);
      return p;
    };
    for (size_t s = 0; s < draws; ++s) {
      const int r = static_cast<int>(rng() % (robots.size() - 1));
      BodySet a, b;
      const Eigen::Vector3d pa = draw(r), pb = draw(r + 1);
      if (!robots[r].Bodies(pa, &a)) continue;
      // b's TCP from pb towards the point of b's base frame nearest pa's
      // world position, bisected on "some body pair overlaps".
      const Eigen::Vector3d target = robots[r + 1].X_WB().inverse() * (robots[r].X_WB() * pa);
      auto any = [&](double t) {
        if (!robots[r + 1].Bodies(pb + t * (target - pb), &b)) return -1;
        for (int i = 0; i < a.count; ++i) {
          for (int j = 0; j < b.count; ++j) {
            if (ObbOverlap(a.body[i], b.body[j])) return 1;
          }
        }
        return 0;
      };
      double lo = 0.0, hi = 1.0;
      if (any(lo) == 0 && any(hi) == 1) {
        for (int it = 0; it < 60; ++it) {
          const double mid = 0.5 * (lo + hi);
          const int v = any(mid);
          if (v < 0) break;
          (v == 1 ? hi : lo) = mid;
        }
      }
      for (const double t : {lo, hi}) {
        if (any(t) < 0) continue;
        for (int i = 0; i < a.count; ++i) {
          for (int j = 0; j < b.count; ++j) out.push_back({a.body[i], b.body[j]});
        }
      }
    }
  }
  return out;
}

struct Tally {
  size_t compared = 0, overlap = 0, differ = 0;
};

// Compares run(jobs, n) with the scalar decision over `pairs`, in batches of
// 1..kMaxSatLaneJobs consecutive pairs (a random length each).
template <class Run>
Tally Compare(const std::vector<Pair>& pairs, double r_eps, double t_eps, double aabb_apart,
              uint64_t seed, Run run) {
  std::mt19937_64 rng(seed);
  Tally t;
  for (size_t next = 0; next < pairs.size();) {
    const int n = static_cast<int>(
        std::min<size_t>(1 + rng() % kMaxSatLaneJobs, pairs.size() - next));
    SatLaneJob jobs[kMaxSatLaneJobs];
    for (int j = 0; j < n; ++j) {
      const Pair& p = pairs[next + j];
      jobs[j] = {p.a.center.data(), p.b.center.data()};
    }
    const uint32_t bits = run(jobs, n);
    for (int j = 0; j < n; ++j) {
      const Pair& p = pairs[next + j];
      const bool ref = Scalar(p.a, p.b, r_eps, t_eps, aabb_apart);
      ++t.compared;
      t.overlap += ref;
      t.differ += ref != static_cast<bool>(bits >> j & 1);
    }
    if (n < 32) {
      EXPECT_EQ(bits >> n, 0u) << "bits beyond the jobs";
    }
    next += n;
  }
  return t;
}

struct Path {
  const char* name;
  uint32_t (*run)(const SatLaneJob*, int, double, double, double) noexcept;
};

std::vector<Path> Paths() {
  std::vector<Path> paths = {{"sse2", &ObbLanesSse2}, {"dispatch", &ObbLanes}};
  if (SatLanesHaveAvx()) paths.push_back({"avx", &ObbLanesAvx});
  return paths;
}

struct Epsilons {
  double r, t;
};
constexpr Epsilons kEpsilons[] = {{kSatEpsilon, kSatEpsilon}, {0.0, 0.0}, {1e-6, 0.0}};

TEST(SatLanesTest, EveryPathGivesTheScalarDecisionOnEveryFamily) {
  size_t total = 0;
  for (const Epsilons& e : kEpsilons) {
    // In chunks (a pair is 240 bytes), 120k draws at the model's epsilons.
    const int chunks = e.r == kSatEpsilon ? 6 : 2;
    for (int chunk = 0; chunk < chunks; ++chunk) {
      const std::vector<Pair> pairs = MakePairs(20000, 7 + chunk, e.r, e.t);
      for (const Path& path : Paths()) {
        for (const double aabb : {kAabbApart, kNoPretest}) {
          const Tally t =
              Compare(pairs, e.r, e.t, aabb, 11 + chunk, [&](const SatLaneJob* jobs, int n) {
                return path.run(jobs, n, e.r, e.t, aabb);
              });
          EXPECT_EQ(t.differ, 0u) << path.name << " at epsilons " << e.r << ", " << e.t
                                  << ", pre-test limit " << aabb;
          // Both answers, in quantity: the bisected families sit on the edge.
          EXPECT_GT(t.overlap, t.compared / 4) << path.name;
          EXPECT_LT(t.overlap, t.compared * 3 / 4) << path.name;
          total += t.compared;
        }
      }
    }
  }
  std::printf("%zu pair decisions compared\n", total);
  EXPECT_GT(total, 5000000u);
}

TEST(SatLanesTest, TheEntryPointsAreTheScalarTestsOnTheModelsBodies) {
  Tally total;
  for (int chunk = 0; chunk < 4; ++chunk) {
    const std::vector<Pair> pairs = ModelPairs(5000, 3 + chunk);
    const Tally t =
        Compare(pairs, kSatEpsilon, kSatEpsilon, kNoPretest, 5 + chunk,
                [](const SatLaneJob* jobs, int n) { return ObbOverlapLanes(jobs, n); });
    EXPECT_EQ(t.differ, 0u);
    const Tally m =
        Compare(pairs, kSatEpsilon, kSatEpsilon, kAabbApart, 5 + chunk,
                [](const SatLaneJob* jobs, int n) { return BodyPairsMeetLanes(jobs, n); });
    EXPECT_EQ(m.differ, 0u);
    total.compared += t.compared;
    total.overlap += t.overlap;
  }
  std::printf("%zu body pairs of the model, %zu overlapping\n", total.compared, total.overlap);
  EXPECT_GT(total.compared, 500000u);
  EXPECT_GT(total.overlap, 1000u);
}

TEST(SatLanesTest, TermsHaveTheScalarBits) {
  // R = A^T B, T = A^T (c_b - c_a) and the slack as sat.cc writes them
  // with Eigen, and the pre-test's reaches and gap as pretest.h does,
  // against the kernel's terms on SSE2 lanes.
  const std::vector<Pair> pairs = MakePairs(40000, 13, kSatEpsilon, kSatEpsilon);
  size_t differ = 0, compared = 0;
  for (size_t g = 0; g + 2 <= pairs.size(); g += 2) {
    SatLaneJob jobs[2];
    const SatLaneJob* lane[2];
    for (int j = 0; j < 2; ++j) {
      const Pair& p = pairs[g + j];
      jobs[j] = {p.a.center.data(), p.b.center.data()};
      lane[j] = &jobs[j];
    }
    sat_lanes::Terms<sat_lanes::Sse2> terms;
    sat_lanes::ComputeTerms<sat_lanes::Sse2>(lane, kSatEpsilon, kSatEpsilon, &terms);
    for (int j = 0; j < 2; ++j) {
      const Pair& p = pairs[g + j];
      const Eigen::Matrix3d R = p.a.axes.transpose() * p.b.axes;
      const Eigen::Vector3d T = p.a.axes.transpose() * (p.b.center - p.a.center);
      const Eigen::Matrix3d AbsR = R.cwiseAbs().array() + kSatEpsilon;
      const double slack = kSatEpsilon * T.cwiseAbs().sum();
      auto lane_value = [&](const __m128d& x) {
        double v[2];
        _mm_storeu_pd(v, x);
        return v[j];
      };
      auto same = [&](double want, const __m128d& got) {
        const double g_value = lane_value(got);
        ++compared;
        // Bits, except that any NaN matches any NaN (payloads are not
        // decisions).
        if (std::isnan(want) && std::isnan(g_value)) return;
        if (std::memcmp(&want, &g_value, sizeof want) != 0) ++differ;
      };
      // The pre-test's, as AabbsApart computes them.
      const Eigen::Vector3d reach_a = AabbReach(p.a), reach_b = AabbReach(p.b);
      const Eigen::Vector3d gap = (p.a.center - p.b.center).cwiseAbs() - reach_a - reach_b;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          same(R(r, c), terms.R[r][c]);
          same(AbsR(r, c), terms.AbsR[r][c]);
        }
        same(T[r], terms.Tv[r]);
        same(reach_a[r], terms.reach_a[r]);
        same(reach_b[r], terms.reach_b[r]);
        same(gap[r], terms.gap[r]);
      }
      same(slack, terms.slack);
    }
  }
  std::printf("%zu terms compared bit for bit\n", compared);
  EXPECT_EQ(differ, 0u) << "of " << compared;
  EXPECT_GT(compared, 1000000u);
}

TEST(SatLanesTest, ControlsWithOneOperationAlteredDiffer) {
  // The comparison must be able to fail: lanes with one operation changed
  // give other decisions on the families above.
  {
    const std::vector<Pair> pairs = MakePairs(20000, 17, 0.0, 0.0);
    const Tally t = Compare(pairs, 0.0, 0.0, kNoPretest, 19, [](const SatLaneJob* jobs, int n) {
      return sat_lanes::Run<GreaterEqual>(jobs, n, 0.0, 0.0, kNoPretest);
    });
    std::printf(">= for >: %zu of %zu decisions differ\n", t.differ, t.compared);
    EXPECT_GT(t.differ, 1000u);
  }
  {
    const std::vector<Pair> pairs = MakePairs(20000, 23, kSatEpsilon, kSatEpsilon);
    const Tally t =
        Compare(pairs, kSatEpsilon, kSatEpsilon, kAabbApart, 29, [](const SatLaneJob* jobs, int n) {
          return sat_lanes::Run<LastBit>(jobs, n, kSatEpsilon, kSatEpsilon, kAabbApart);
        });
    std::printf("sums off by an ulp: %zu of %zu decisions differ\n", t.differ, t.compared);
    EXPECT_GT(t.differ, 1000u);
  }
  {
    // The pre-test at 2e-9 instead of 1e-9: the pairs on its edge that
    // only the pre-test calls apart now overlap.
    const std::vector<Pair> pairs = MakePairs(20000, 31, 1e-6, 0.0);
    const Tally t = Compare(pairs, 1e-6, 0.0, kAabbApart, 37, [](const SatLaneJob* jobs, int n) {
      return ObbLanes(jobs, n, 1e-6, 0.0, 2 * kAabbApart);
    });
    std::printf("pre-test limit doubled: %zu of %zu decisions differ\n", t.differ, t.compared);
    EXPECT_GT(t.differ, 1000u);
  }
}

}  // namespace
}  // namespace ctab
