// ctab_query_motion on three-valued tables (conservative advancement
// through boundary cells, runtime/src/motion_advance.cc) against a
// fine-step reference that shares no code with it: the exact check
// (ExactChecker) at 10^4 steps of every motion, and 20 times denser on the
// steps that are near a contact (where a model with every body grown by
// 0.5 mm collides). Motions: long (anywhere to anywhere), short (2 % of
// each axis), the sim's (4 mm) and grazing ones through points bisected
// onto the collision surface, across it, or along it up to 3 mm outside,
// 0.3 mm inside or touching it at one reference step. Every shipped config
// (grid 8, so the build stays quick), and two_delta with a tool on each
// robot (so cells are proven colliding).
//
// Asserted: no missed motion (the table says free, the reference finds a
// collision), and the false alarms (the table says collision, the
// reference finds none) of the long, short and sim motions at most 1 % of
// those the reference finds free (grazing ones are printed). Negative
// control: with a zero speed bound the same reference finds missed motions.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "builder/shard/build_api.h"
#include "builder/shard/three_valued.h"
#include "builder/swept/pair_plan.h"
#include "common/format/table_writer.h"
#include "common/model/exact_check.h"
#include "ctab/ctab.h"
#include "runtime/src/table.h"
#include "tests/builder/build_test_util.h"
#include "tests/runtime/synthetic_table.h"

namespace ctab {
namespace {

struct Case {
  std::string name;
  std::string config;  // configs/<config>.yaml
  bool tools;          // a boom tool on every robot
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

constexpr uint32_t kGrid = 8;
constexpr int kSteps = 10000;      // reference steps per motion
constexpr int kDense = 20;         // substeps of a near-contact step
constexpr double kNearGrow = 5e-4;  // m: bodies grown by this detect near contacts

CellConfig ConfigOf(const Case& c) {
  CellConfig config = testing::LoadConfig(c.config, {kGrid, kGrid, kGrid});
  if (c.tools) {
    for (RobotConfig& r : config.robots) r.tools.push_back({{0.0, 0.0, -0.05}, {0.2, 0.12, 0.05}});
  }
  return config;
}

// Every body grown by `grow` along each of its axes: a box grown so holds
// every point within `grow` of the box, so this model collides wherever the
// real bodies are within 2 grow of each other.
CellConfig Grown(CellConfig config, double grow) {
  for (RobotConfig& r : config.robots) {
    r.geometry.lower_arm_width += 2 * grow;
    r.geometry.rod_radius += grow;
    for (ToolBox& t : r.tools) {
      for (double& h : t.half_extents) h += grow;
    }
  }
  return config;
}

const std::string& TableBytes(const Case& c) {
  static std::map<std::string, std::string> cache;
  auto it = cache.find(c.name);
  if (it != cache.end()) return it->second;
  const CellConfig config = ConfigOf(c);
  BuildOptions o;
  o.table = config.table;
  o.threads = 2;
  Result<TableContent> built = BuildTable(config, o);
  EXPECT_TRUE(built.ok()) << built.status().ToString();
  TableContent content = std::move(built).value();
  EXPECT_TRUE(MakeThreeValued(config, 2, &content).ok());
  return cache[c.name] = *SerializeTable(content);
}

struct Motion {
  std::vector<double> from, to;
  const char* kind;
};

// The motions of the header, seeded.
std::vector<Motion> Motions(const CellConfig& config, const ExactChecker& exact, uint64_t seed,
                            int per_kind, int grazing) {
  testing::SplitMix rng(seed);
  const size_t n = 3 * config.robots.size();
  std::vector<double> lo(n), hi(n);
  for (size_t i = 0; i < n; ++i) {
    lo[i] = config.robots[i / 3].workspace.min[i % 3];
    hi[i] = config.robots[i / 3].workspace.max[i % 3];
  }
  auto uniform = [&](std::vector<double>* p) {
    p->resize(n);
    for (size_t i = 0; i < n; ++i) (*p)[i] = lo[i] + (hi[i] - lo[i]) * rng.Uniform();
  };
  auto clamp = [&](std::vector<double>* p) {
    for (size_t i = 0; i < n; ++i) (*p)[i] = std::clamp((*p)[i], lo[i], hi[i]);
  };
  std::vector<Motion> out;
  for (int k = 0; k < per_kind; ++k) {
    Motion m{{}, {}, "long"};
    uniform(&m.from);
    uniform(&m.to);
    out.push_back(m);
    Motion s{m.from, m.to, "short"};
    for (size_t i = 0; i < n; ++i) s.to[i] = m.from[i] + 0.02 * (hi[i] - lo[i]) * (2 * rng.Uniform() - 1);
    clamp(&s.to);
    out.push_back(s);
    Motion q{m.from, m.to, "sim"};
    for (size_t r = 0; r < n / 3; ++r) {
      double d[3], len = 0;
      for (double& x : d) {
        x = 2 * rng.Uniform() - 1;
        len += x * x;
      }
      len = std::sqrt(len) + 1e-12;
      for (int a = 0; a < 3; ++a) q.to[3 * r + a] = m.from[3 * r + a] + 0.004 * d[a] / len;
    }
    clamp(&q.to);
    out.push_back(q);
  }
  // Grazing: a point on the collision surface (bisected between a free and
  // a colliding uniform point), a motion of 2 to 50 mm per coordinate
  // through it in a random direction, shifted by up to 3 mm.
  std::vector<double> a, b, mid(n);
  for (int k = 0, tries = 0; k < grazing && tries < 100 * grazing; ++tries) {
    uniform(&a);
    uniform(&b);
    const bool ca = exact.Check(a.data()).kind == AnswerKind::kCollision;
    const bool cb = exact.Check(b.data()).kind == AnswerKind::kCollision;
    if (ca == cb) continue;
    if (ca) std::swap(a, b);  // a free, b colliding
    for (int it = 0; it < 40; ++it) {
      for (size_t i = 0; i < n; ++i) mid[i] = 0.5 * (a[i] + b[i]);
      (exact.Check(mid.data()).kind == AnswerKind::kCollision ? b : a) = mid;
    }
    // A quarter cross the surface (a random direction, a random shift);
    // the others run along it (the direction made orthogonal to the
    // bisection's, which points out of the collision).
    const double len = 0.002 + 0.048 * rng.Uniform(), shift = 0.003 * rng.Uniform();
    std::vector<double> d(n), o(n), normal(n);
    double nn = 0;
    for (size_t i = 0; i < n; ++i) {
      normal[i] = a[i] - b[i];
      nn += normal[i] * normal[i];
      d[i] = 2 * rng.Uniform() - 1;
      o[i] = 2 * rng.Uniform() - 1;
    }
    if (k % 4 != 0 && nn > 0) {
      double dn = 0;
      for (size_t i = 0; i < n; ++i) dn += d[i] * normal[i];
      // Along it: up to 3 mm outside, up to 0.3 mm inside, or through the
      // colliding end of the bisection itself at s = 0.5 (a step of the
      // reference): a contact as brief as the surface allows, the hardest
      // to step over.
      const double side = k % 4 == 1 ? 1.0 : k % 4 == 2 ? -0.1 : 0.0;
      for (size_t i = 0; i < n; ++i) {
        d[i] -= dn / nn * normal[i];
        o[i] = side * normal[i] / std::sqrt(nn);
      }
    }
    const std::vector<double>& centre = k % 4 == 3 ? b : a;
    Motion g{a, a, "grazing"};
    for (size_t i = 0; i < n; ++i) {
      g.from[i] = centre[i] + shift * o[i] - 0.5 * len * d[i];
      g.to[i] = centre[i] + shift * o[i] + 0.5 * len * d[i];
    }
    clamp(&g.from);
    clamp(&g.to);
    out.push_back(g);
    ++k;
  }
  return out;
}

struct Reference {
  const ExactChecker* exact;
  const ExactChecker* grown;
  // True if the exact check collides at some step of from -> to: kSteps
  // steps, and kDense substeps around every step that is near a contact.
  bool Collides(const Motion& m) const {
    const size_t n = m.from.size();
    std::vector<double> p(n);
    auto at = [&](double s) {
      for (size_t i = 0; i < n; ++i) p[i] = m.from[i] + s * (m.to[i] - m.from[i]);
      return p.data();
    };
    std::vector<int> near;
    for (int k = 0; k <= kSteps; ++k) {
      const double s = static_cast<double>(k) / kSteps;
      if (exact->Check(at(s)).kind == AnswerKind::kCollision) return true;
      if (grown->Check(at(s)).kind == AnswerKind::kCollision) near.push_back(k);
    }
    for (int k : near) {
      for (int j = -kDense + 1; j < kDense; ++j) {
        const double s = (k + static_cast<double>(j) / kDense) / kSteps;
        if (s < 0 || s > 1) continue;
        if (exact->Check(at(s)).kind == AnswerKind::kCollision) return true;
      }
    }
    return false;
  }
};

struct Tally {
  int motions = 0, reference_free = 0, missed = 0, false_alarms = 0;
  std::string first_missed;
};

Tally RunMotions(rt::Table* table, const std::vector<Motion>& motions, const Reference& ref,
          const char* only_kind = nullptr) {
  Tally t;
  for (const Motion& m : motions) {
    if (only_kind != nullptr && std::string(m.kind) != only_kind) continue;
    uint64_t pairs = 0;
    const int r = table->QueryMotion(m.from.data(), m.to.data(), &pairs);
    EXPECT_TRUE(r == CTAB_FREE || r == CTAB_COLLISION) << r;
    const bool collides = ref.Collides(m);
    ++t.motions;
    t.reference_free += !collides;
    if (collides && r == CTAB_FREE) {
      if (t.missed++ == 0) {
        char b[64];
        t.first_missed = std::string(m.kind) + ":";
        for (double v : m.from) t.first_missed += (std::snprintf(b, sizeof b, " %.17g", v), b);
        t.first_missed += " ->";
        for (double v : m.to) t.first_missed += (std::snprintf(b, sizeof b, " %.17g", v), b);
      }
    }
    t.false_alarms += !collides && r == CTAB_COLLISION;
  }
  return t;
}

class MotionAdvanceTest : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    config_ = ConfigOf(GetParam());
    exact_ = std::make_unique<ExactChecker>(MakeExactChecker(config_));
    grown_ = std::make_unique<ExactChecker>(Grown(config_, kNearGrow), exact_->pairs());
    const std::string& bytes = TableBytes(GetParam());
    std::string detail;
    ASSERT_EQ(rt::Table::OpenMemory(bytes.data(), bytes.size(), &table_, &detail), 0) << detail;
    ASSERT_TRUE(table_->three_valued());
  }
  CellConfig config_;
  std::unique_ptr<ExactChecker> exact_, grown_;
  std::unique_ptr<rt::Table> table_;
};

TEST_P(MotionAdvanceTest, NoMissedMotionAndFewFalseAlarms) {
  const std::vector<Motion> motions = Motions(config_, *exact_, 17, 40, 100);
  const Reference ref{exact_.get(), grown_.get()};
  Tally all, spread;  // spread: the long, short and sim motions
  for (const char* kind : {"long", "short", "sim", "grazing"}) {
    const Tally t = RunMotions(table_.get(), motions, ref, kind);
    std::printf("%-22s %-8s motions %4d  reference free %4d  missed %d  false alarms %d (%.2f %%)\n",
                GetParam().name.c_str(), kind, t.motions, t.reference_free, t.missed,
                t.false_alarms, t.reference_free ? 100.0 * t.false_alarms / t.reference_free : 0.0);
    EXPECT_EQ(t.missed, 0) << kind << " first missed motion " << t.first_missed;
    all.motions += t.motions;
    all.reference_free += t.reference_free;
    all.missed += t.missed;
    all.false_alarms += t.false_alarms;
    if (std::string(kind) != "grazing") {
      spread.reference_free += t.reference_free;
      spread.false_alarms += t.false_alarms;
    }
  }
  // Enough of both kinds that the figures mean something.
  EXPECT_GT(all.reference_free, all.motions / 4);
  EXPECT_LT(all.reference_free, all.motions);
  // The 1 % target holds for motions spread over the workspaces; grazing
  // ones (run within 3 mm of a contact by construction) are reported: along
  // a contact the steps shrink with the gap and the step cap is reached.
  EXPECT_LE(spread.false_alarms * 100, spread.reference_free) << "false alarms above 1 %";
}

// The negative control: the same reference catches a missing speed bound
// (zero: every window proven by its first sample). Smaller wrong bounds
// (x 0.25, x 0.1) are printed, not asserted: on these motions they are not
// caught, since a step lands in a contact rather than beyond it unless it
// jumps a whole brief contact, and the bound is several times the rate at
// which the gap closes along a contact. Run without the checks at the
// motion's ends (motion_advance.cc (6)), so that the steps alone decide:
// the motions the zero bound misses here collide at an end, where those
// checks find them whatever the bound (asserted: with them fewer are
// missed).
TEST_P(MotionAdvanceTest, AWrongSpeedBoundIsCaught) {
  const std::vector<Motion> motions = Motions(config_, *exact_, 23, 0, 80);
  const Reference ref{exact_.get(), grown_.get()};
  for (double scale : {0.0, 0.1, 0.25}) {
    table_->SetMotionSpeedScaleForTesting(scale, /*end_checks=*/false);
    const Tally t = RunMotions(table_.get(), motions, ref);
    std::printf("%-22s speed bound x %.2f: %d grazing motions, missed %d\n",
                GetParam().name.c_str(), scale, t.motions, t.missed);
    if (scale == 0.0) {
      EXPECT_GT(t.missed, 0) << "a zero speed bound went unnoticed";
      // The ends' checks find motions the steps miss.
      table_->SetMotionSpeedScaleForTesting(scale, /*end_checks=*/true);
      const int with_ends = RunMotions(table_.get(), motions, ref).missed;
      std::printf("%-22s speed bound x 0.00 with the ends' checks: missed %d\n",
                  GetParam().name.c_str(), with_ends);
      EXPECT_LT(with_ends, t.missed);
    }
  }
  table_->SetMotionSpeedScaleForTesting(1.0);
  EXPECT_EQ(RunMotions(table_.get(), motions, ref).missed, 0);
}

INSTANTIATE_TEST_SUITE_P(Configs, MotionAdvanceTest,
                         ::testing::Values(Case{"two_delta", "two_delta", false},
                                           Case{"two_delta_fine", "two_delta_fine", false},
                                           Case{"three_delta_line", "three_delta_line", false},
                                           Case{"two_delta_tools", "two_delta", true}),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace ctab
