// The arm lanes (common/model/arm_lanes.h) against DeltaRobot::ArmBody,
// the scalar model: the same reachability and the same box bits for every
// arm of every robot of every shipped config, over millions of TCPs in the
// workspaces, far outside them (unreachable), on the reach surface
// (|K| = rho to rounding, where sqrt(1 - (K/rho)^2) cancels), near the
// singular arm configuration rho = 0, and at non-finite and extreme
// values; in batches of every size, mixing robots and arms as the exact
// check does. A control runs the same comparison on lanes with one dot
// product summed in another order and must see differences.
#include "common/model/arm_lanes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "common/model/arm_lanes_kernel.h"
#include "common/model/delta_robot.h"
#include "model_test_util.h"

namespace ctab {
namespace {

using testing::LoadShipped;

// Lanes whose dot products sum as a0 b0 + (a1 b1 + a2 b2): one reordered
// operation, which the comparison must catch.
struct Reordered : arm_lanes::Sse2 {
  static T Dot3(const T* a, const T* b) {
    return Add(Mul(a[0], b[0]), Add(Mul(a[1], b[1]), Mul(a[2], b[2])));
  }
};

struct Tcp {
  int robot;
  Eigen::Vector3d p_B, p_W;
};

// TCPs for every robot of `robots`, of the kinds the header lists.
std::vector<Tcp> MakeTcps(const std::vector<DeltaRobot>& robots, size_t per_robot,
                          uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Tcp> out;
  auto add = [&](int r, const Eigen::Vector3d& p) {
    out.push_back({r, p, robots[r].X_WB() * p});
  };
  for (int r = 0; r < static_cast<int>(robots.size()); ++r) {
    const DeltaRobot& robot = robots[r];
    const WorkspaceBox& ws = robot.config().workspace;
    const DeltaGeometry& g = robot.config().geometry;
    const double reach = g.base_radius + g.upper_arm + g.lower_arm;
    Eigen::Vector3d lo, hi;
    for (int k = 0; k < 3; ++k) {
      lo[k] = ws.min[k];
      hi[k] = ws.max[k];
    }
    const Eigen::Vector3d mid = 0.5 * (lo + hi);
    auto in_box = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = a[k] + (b[k] - a[k]) * unit(rng);
      return p;
    };
    auto all_reach = [&](const Eigen::Vector3d& p) {
      Obb box;
      const Eigen::Vector3d p_W = robot.X_WB() * p;
      for (int i = 0; i < 3; ++i) {
        if (!robot.ArmBody(i, p, p_W, &box)) return false;
      }
      return true;
    };
    for (size_t s = 0; s < per_robot; ++s) {
      switch (s % 5) {
        case 0:
        case 1:  // the workspace
          add(r, in_box(lo, hi));
          break;
        case 2:  // the whole reach and beyond: mostly unreachable arms
          add(r, in_box(Eigen::Vector3d::Constant(-1.2 * reach),
                        Eigen::Vector3d::Constant(1.2 * reach)));
          break;
        case 3: {  // the reach surface: bisect from the workspace's middle outwards
          Eigen::Vector3d dir(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
          dir.normalize();
          double in = 0.0, outside = 2.0 * reach;
          if (!all_reach(mid)) break;
          for (int it = 0; it < 60; ++it) {
            const double m = 0.5 * (in + outside);
            (all_reach(mid + m * dir) ? in : outside) = m;
          }
          add(r, mid + in * dir);
          add(r, mid + outside * dir);
          break;
        }
        case 4: {  // near rho = 0 for one arm: d = p + (plate - base) e_i small
          const int i = static_cast<int>(s / 5 % 3);
          const double scale = std::pow(10.0, -16.0 + 15.0 * unit(rng));
          Eigen::Vector3d p = -(g.plate_radius - g.base_radius) * robot.e(i);
          for (int k = 0; k < 3; ++k) p[k] += scale * (unit(rng) - 0.5);
          add(r, p);
          break;
        }
      }
    }
    const double inf = std::numeric_limits<double>::infinity();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (const Eigen::Vector3d& p :
         {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(nan, 0, -0.7), Eigen::Vector3d(0, inf, -0.7),
          Eigen::Vector3d(0, 0, -inf), Eigen::Vector3d(1e300, -1e300, 1e300),
          Eigen::Vector3d(4.9e-324, -4.9e-324, -0.7), Eigen::Vector3d(-0.0, -0.0, -0.7),
          mid}) {
      add(r, p);
    }
  }
  return out;
}

// Compares lanes (run(jobs, n) on jobs built like DeltaRobot::ArmBodies')
// with ArmBody over `tcps`, in batches of 1..kMaxArmLaneJobs arms of random
// robots, TCPs and arms; returns the number of arms that differ
// (reachability, or any bit of a reachable arm's box).
template <class Run>
size_t CountDifferences(const std::vector<DeltaRobot>& robots, const std::vector<Tcp>& tcps,
                        uint64_t seed, size_t* compared, Run run) {
  std::mt19937_64 rng(seed);
  size_t differ = 0;
  *compared = 0;
  size_t next = 0;
  while (next < tcps.size()) {
    const int n = 1 + static_cast<int>(rng() % kMaxArmLaneJobs);
    ArmLaneJob jobs[kMaxArmLaneJobs];
    Obb lane_box[kMaxArmLaneJobs];
    int arm[kMaxArmLaneJobs];
    const Tcp* tcp[kMaxArmLaneJobs];
    for (int j = 0; j < n; ++j) {
      // Mostly consecutive TCPs (every one is used), sometimes a repeat.
      tcp[j] = &tcps[next < tcps.size() && rng() % 4 != 0 ? next++ : rng() % tcps.size()];
      arm[j] = static_cast<int>(rng() % 3);
      const DeltaRobot& robot = robots[tcp[j]->robot];
      lane_box[j] = Obb();
      jobs[j] = {&robot.arm_constants(arm[j]), tcp[j]->p_B.data(), tcp[j]->p_W.data(),
                 lane_box[j].center.data(), lane_box[j].axes.data(), lane_box[j].half.data()};
    }
    const uint64_t bits = run(jobs, n);
    for (int j = 0; j < n; ++j) {
      const DeltaRobot& robot = robots[tcp[j]->robot];
      Obb ref;
      const bool ref_reach = robot.ArmBody(arm[j], tcp[j]->p_B, tcp[j]->p_W, &ref);
      const bool reach = bits >> (2 * j) & 1;
      const bool rare = bits >> (2 * j + 1) & 1;
      ++*compared;
      if (reach != ref_reach) {
        ++differ;
        continue;
      }
      if (!reach || rare) continue;  // rare: ArmBodies computes it with ArmBody
      if (std::memcmp(lane_box[j].center.data(), ref.center.data(), 3 * sizeof(double)) != 0 ||
          std::memcmp(lane_box[j].axes.data(), ref.axes.data(), 9 * sizeof(double)) != 0 ||
          std::memcmp(lane_box[j].half.data(), ref.half.data(), 3 * sizeof(double)) != 0) {
        ++differ;
      }
    }
  }
  return differ;
}

std::vector<std::string> AllShipped() {
  std::vector<std::string> names = testing::ShippedConfigNames();
  names.push_back("four_delta_conveyor");
  return names;
}

std::vector<DeltaRobot> RobotsOf(const CellConfig& config) {
  std::vector<DeltaRobot> robots;
  for (const RobotConfig& r : config.robots) robots.emplace_back(r);
  return robots;
}

// The paths ArmBoxLanes may take on this machine: SSE2 always, AVX if the
// CPU has it (the dispatching entry point is one of them).
struct Path {
  const char* name;
  uint64_t (*run)(const ArmLaneJob*, int) noexcept;
};
std::vector<Path> Paths() {
  std::vector<Path> paths = {{"sse2", &ArmBoxLanesSse2}, {"dispatch", &ArmBoxLanes}};
  if (ArmLanesHaveAvx()) paths.push_back({"avx", &ArmBoxLanesAvx});
  return paths;
}

TEST(ArmLanesTest, EveryArmHasArmBodysBitsOnEveryShippedConfig) {
  const std::vector<Path> paths = Paths();
  std::vector<size_t> total(paths.size(), 0);
  for (const std::string& name : AllShipped()) {
    const CellConfig config = LoadShipped(name);
    ASSERT_FALSE(config.robots.empty()) << name;
    const std::vector<DeltaRobot> robots = RobotsOf(config);
    const std::vector<Tcp> tcps = MakeTcps(robots, 1'000'000 / robots.size(), 11);
    for (size_t i = 0; i < paths.size(); ++i) {
      size_t compared = 0;
      EXPECT_EQ(CountDifferences(robots, tcps, 5, &compared, paths[i].run), 0u)
          << paths[i].name << " " << name;
      EXPECT_GE(compared, tcps.size()) << name;
      total[i] += compared;
    }
  }
  for (size_t i = 0; i < paths.size(); ++i) EXPECT_GE(total[i], 4'000'000u) << paths[i].name;
}

TEST(ArmLanesTest, TheComparisonSeesOneReorderedDotProduct) {
  const CellConfig config = LoadShipped("two_delta");
  const std::vector<DeltaRobot> robots = RobotsOf(config);
  const std::vector<Tcp> tcps = MakeTcps(robots, 100'000, 11);
  size_t compared = 0;
  const size_t same = CountDifferences(robots, tcps, 5, &compared, &arm_lanes::Run<arm_lanes::Sse2>);
  EXPECT_EQ(same, 0u);
  const size_t differ =
      CountDifferences(robots, tcps, 5, &compared, &arm_lanes::Run<Reordered>);
  EXPECT_GT(differ, compared / 100) << differ << " of " << compared;
}

TEST(ArmLanesTest, TheTcpsReachTheRareAndUnreachableCases) {
  // The cases the header claims are exercised are: unreachable arms,
  // reachable ones, and arms on the reach surface (s_alpha tiny).
  const CellConfig config = LoadShipped("two_delta");
  const std::vector<DeltaRobot> robots = RobotsOf(config);
  const std::vector<Tcp> tcps = MakeTcps(robots, 100'000, 11);
  size_t reach = 0, unreachable = 0, surface = 0;
  for (const Tcp& t : tcps) {
    for (int i = 0; i < 3; ++i) {
      Obb box;
      if (robots[t.robot].ArmBody(i, t.p_B, t.p_W, &box)) {
        ++reach;
      } else {
        ++unreachable;
      }
    }
    Eigen::Vector3d theta;
    if (robots[t.robot].InverseKinematics(t.p_B, &theta)) {
      // On the surface the elbow-out and elbow-in branches meet.
      const DeltaGeometry& g = robots[t.robot].config().geometry;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d d = t.p_B + (g.plate_radius - g.base_radius) * robots[t.robot].e(i);
        const double rho = std::hypot(d.dot(robots[t.robot].e(i)), d.z());
        const double K =
            (d.squaredNorm() + g.upper_arm * g.upper_arm - g.lower_arm * g.lower_arm) /
            (2.0 * g.upper_arm);
        if (rho - std::abs(K) < 1e-12) ++surface;
      }
    }
  }
  EXPECT_GT(reach, tcps.size());
  EXPECT_GT(unreachable, tcps.size() / 4);
  EXPECT_GT(surface, 1000u);
}

TEST(ArmLanesTest, BodiesAndArmBodiesAreArmBodyAndToolBody) {
  for (const std::string& name : AllShipped()) {
    const CellConfig config = LoadShipped(name);
    const std::vector<DeltaRobot> robots = RobotsOf(config);
    const std::vector<Tcp> tcps = MakeTcps(robots, 20'000, 3);
    size_t reachable = 0;
    for (const Tcp& t : tcps) {
      const DeltaRobot& robot = robots[t.robot];
      BodySet set;
      const bool ok = robot.Bodies(t.p_B, &set);
      bool ref_ok = true;
      BodySet ref;
      for (int i = 0; i < 3; ++i) ref_ok &= robot.ArmBody(i, t.p_B, t.p_W, &ref.body[i]);
      ASSERT_EQ(ok, ref_ok) << name;
      if (!ok) continue;
      ++reachable;
      ASSERT_EQ(set.count, robot.body_count());
      for (int j = 3; j < robot.body_count(); ++j) robot.ToolBody(j - 3, t.p_W, &ref.body[j]);
      for (int b = 0; b < set.count; ++b) {
        ASSERT_EQ(std::memcmp(set.body[b].center.data(), ref.body[b].center.data(), 24), 0);
        ASSERT_EQ(std::memcmp(set.body[b].axes.data(), ref.body[b].axes.data(), 72), 0);
        ASSERT_EQ(std::memcmp(set.body[b].half.data(), ref.body[b].half.data(), 24), 0);
      }
    }
    EXPECT_GT(reachable, tcps.size() / 3) << name;
  }
}

}  // namespace
}  // namespace ctab
