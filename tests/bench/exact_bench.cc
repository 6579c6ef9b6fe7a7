// The exact check per configuration (IK + bodies + all SATs), ours against
// an FCL-based check (fcl::collide on the same boxes, same early exits),
// and the box test alone: our SAT against fcl::OBB<double>::overlap. Also
// the cost of one cell's swept bodies for each subdivision count.
// Run (Release): exact_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true (or make bench, ci/bench).
// items_per_second is queries (or box pairs) per second; ns per item is
// 1e9 / that. Invariant: ours and FCL get the same seeded queries and box
// pairs, so both see the same collision rate (a counter of each).
// History and figures: docs/benchmarks.md.
#include <benchmark/benchmark.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/math/bv/OBB.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <Eigen/Geometry>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "builder/config/cell_config.h"
#include "common/model/exact_check.h"
#include "builder/swept/pair_plan.h"
#include "common/model/sat.h"
#include "builder/swept/swept_bodies.h"

namespace ctab {
namespace {

const char* const kConfigs[] = {"two_delta", "two_delta_fine", "three_delta_line"};

const CellConfig& Config(int index) {
  static std::vector<CellConfig> configs = [] {
    std::vector<CellConfig> out;
    for (const char* name : kConfigs) {
      Result<CellConfig> c =
          LoadCellConfig(std::string(CTAB_SOURCE_DIR) + "/configs/" + name + ".yaml");
      if (!c.ok()) {
        std::fprintf(stderr, "%s\n", c.status().ToString().c_str());
        std::abort();  // a benchmark binary's main-level failure
      }
      out.push_back(*c);
    }
    return out;
  }();
  return configs[index];
}

// 4096 uniform random queries inside the workspaces (same seed for ours
// and FCL, so both see the same collision rate).
std::vector<double> Queries(const CellConfig& config) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> q;
  for (int s = 0; s < 4096; ++s) {
    for (const RobotConfig& r : config.robots) {
      for (int k = 0; k < 3; ++k)
        q.push_back(r.workspace.min[k] + (r.workspace.max[k] - r.workspace.min[k]) * u(rng));
    }
  }
  return q;
}

void BM_ExactCheckOurs(benchmark::State& state) {
  const CellConfig& config = Config(static_cast<int>(state.range(0)));
  const ExactChecker checker = MakeExactChecker(config);
  const std::vector<double> q = Queries(config);
  const size_t stride = 3 * config.robots.size(), n = q.size() / stride;
  size_t i = 0;
  int64_t collisions = 0;
  for (auto _ : state) {
    const ExactAnswer a = checker.Check(&q[stride * i]);
    collisions += a.kind == AnswerKind::kCollision;
    benchmark::DoNotOptimize(a);
    if (++i == n) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["collision_rate"] = static_cast<double>(collisions) / state.iterations();
  state.SetLabel(config.cell);
}

// The same check with FCL doing the box tests: our IK and bodies, then
// fcl::collide on every body pair of every planned pair, stopping at the
// first colliding body pair of a robot pair (as ExactChecker does).
class FclCheck {
 public:
  explicit FclCheck(const CellConfig& config) : checker_(MakeExactChecker(config)) {
    for (const DeltaRobot& robot : checker_.robots()) {
      std::vector<Body> bodies;
      for (int b = 0; b < robot.body_count(); ++b) {
        auto box = std::make_shared<fcl::Box<double>>(1, 1, 1);
        bodies.push_back(Body{box, std::make_unique<fcl::CollisionObject<double>>(box)});
      }
      robots_.push_back(std::move(bodies));
    }
  }

  bool Check(const double* tcp) {
    for (size_t r = 0; r < robots_.size(); ++r) {
      BodySet set;
      if (!checker_.robots()[r].Bodies(Eigen::Vector3d(tcp[3 * r], tcp[3 * r + 1], tcp[3 * r + 2]),
                                       &set))
        return false;
      for (int b = 0; b < set.count; ++b) {
        Body& body = robots_[r][b];
        body.box->side = 2.0 * set.body[b].half;
        body.box->computeLocalAABB();
        fcl::Transform3<double> X = fcl::Transform3<double>::Identity();
        X.linear() = set.body[b].axes;
        X.translation() = set.body[b].center;
        body.object->setTransform(X);
        body.object->computeAABB();
      }
    }
    bool any = false;
    for (const RobotPair& pair : checker_.pairs()) {
      bool hit = false;
      for (size_t i = 0; i < robots_[pair.a].size() && !hit; ++i) {
        for (size_t j = 0; j < robots_[pair.b].size() && !hit; ++j) {
          fcl::CollisionRequest<double> request;
          fcl::CollisionResult<double> result;
          fcl::collide(robots_[pair.a][i].object.get(), robots_[pair.b][j].object.get(), request,
                       result);
          hit = result.isCollision();
        }
      }
      any = any || hit;
    }
    return any;
  }

 private:
  struct Body {
    std::shared_ptr<fcl::Box<double>> box;
    std::unique_ptr<fcl::CollisionObject<double>> object;
  };
  ExactChecker checker_;
  std::vector<std::vector<Body>> robots_;
};

void BM_ExactCheckFcl(benchmark::State& state) {
  const CellConfig& config = Config(static_cast<int>(state.range(0)));
  FclCheck check(config);
  const std::vector<double> q = Queries(config);
  const size_t stride = 3 * config.robots.size(), n = q.size() / stride;
  size_t i = 0;
  int64_t collisions = 0;
  for (auto _ : state) {
    const bool c = check.Check(&q[stride * i]);
    collisions += c;
    benchmark::DoNotOptimize(c);
    if (++i == n) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["collision_rate"] = static_cast<double>(collisions) / state.iterations();
  state.SetLabel(config.cell);
}

// Random box pairs like the robots' (0.01 .. 0.5 m half extents, random
// orientation, distances giving about half overlaps).
struct BoxPairs {
  std::vector<Obb> a, b;
  std::vector<fcl::OBB<double>> fa, fb;
};

const BoxPairs& Pairs() {
  static BoxPairs p = [] {
    BoxPairs out;
    std::mt19937_64 rng(2);
    std::normal_distribution<double> n;
    std::uniform_real_distribution<double> size(0.01, 0.5), dist(0.0, 1.0);
    for (int s = 0; s < 4096; ++s) {
      Obb x, y;
      for (Obb* box : {&x, &y}) {
        box->axes =
            Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
        box->half = Eigen::Vector3d(size(rng), size(rng), size(rng));
      }
      y.center = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * dist(rng) *
                 (x.half.norm() + y.half.norm());
      out.a.push_back(x);
      out.b.push_back(y);
      fcl::OBB<double> fx, fy;
      fx.axis = x.axes;
      fx.To = x.center;
      fx.extent = x.half;
      fy.axis = y.axes;
      fy.To = y.center;
      fy.extent = y.half;
      out.fa.push_back(fx);
      out.fb.push_back(fy);
    }
    return out;
  }();
  return p;
}

void BM_SatOurs(benchmark::State& state) {
  const BoxPairs& p = Pairs();
  size_t i = 0;
  int64_t hits = 0;
  for (auto _ : state) {
    const bool o = ObbOverlap(p.a[i], p.b[i]);
    hits += o;
    benchmark::DoNotOptimize(o);
    if (++i == p.a.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["overlap_rate"] = static_cast<double>(hits) / state.iterations();
}

void BM_SatFclObb(benchmark::State& state) {
  const BoxPairs& p = Pairs();
  size_t i = 0;
  int64_t hits = 0;
  for (auto _ : state) {
    const bool o = p.fa[i].overlap(p.fb[i]);
    hits += o;
    benchmark::DoNotOptimize(o);
    if (++i == p.fa.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["overlap_rate"] = static_cast<double>(hits) / state.iterations();
}

// One robot cell's swept bodies (two_delta_fine, random cells), by k.
void BM_SweptBodiesPerCell(benchmark::State& state) {
  const CellConfig& config = Config(1);
  const DeltaRobot robot(config.robots[0]);
  SweptOptions options;
  options.subdivisions = static_cast<int>(state.range(0));
  std::mt19937_64 rng(3);
  std::vector<TcpBox> cells;
  for (int s = 0; s < 256; ++s) {
    cells.push_back(GridCellBox(config.robots[0], config.grid,
                                {static_cast<uint32_t>(rng() % config.grid[0]),
                                 static_cast<uint32_t>(rng() % config.grid[1]),
                                 static_cast<uint32_t>(rng() % config.grid[2])}));
  }
  size_t i = 0;
  BodySet out;
  for (auto _ : state) {
    SweptBodies(robot, cells[i], options, &out);
    benchmark::DoNotOptimize(out);
    if (++i == cells.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_ExactCheckOurs)->DenseRange(0, 2);
BENCHMARK(BM_ExactCheckFcl)->DenseRange(0, 2);
BENCHMARK(BM_SatOurs);
BENCHMARK(BM_SatFclObb);
BENCHMARK(BM_SweptBodiesPerCell)->Arg(1)->Arg(2)->Arg(4)->Arg(8);

}  // namespace
}  // namespace ctab

BENCHMARK_MAIN();
