// The DDS service answers exactly on a three-valued table: `ctab serve` on
// loopback with a table built by `ctab-build build --cells three` from the
// shipped default cell gives, for uniform queries and for queries on both
// sides of the collision surface (bisected to 1e-9 m), the answer of the
// exact model (ExactChecker, the implementation `ctab-build exact` uses):
// the same status and the same colliding pairs. Control: the two-valued
// table of the same cell, served the same way, disagrees on some of the
// free side of the boundary queries (its false alarms), so the comparison
// can tell a table that is not exact.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "builder/config/cell_config.h"
#include "builder/swept/pair_plan.h"
#include "common/model/exact_check.h"
#include "ctab/ctab.h"
#include "runtime/dds/client.h"
#include "runtime/dds/ctab_dds_client.h"
#include "tests/dds/child_process.h"
#include "tests/dds/loopback_env.h"
#include "tests/dds/test_tables.h"

namespace ctab::dds {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing::Bin;
using testing::ChildProcess;

struct Query {
  std::vector<double> tcp;
  int status = 0;  // the exact model's
  uint64_t pairs = 0;
  bool boundary_free_side = false;
};

int ExactStatus(const ExactChecker& checker, const double* tcp, uint64_t* pairs) {
  const ExactAnswer a = checker.Check(tcp);
  *pairs = a.kind == AnswerKind::kCollision ? a.pair_mask : 0;
  switch (a.kind) {
    case AnswerKind::kFree: return CTAB_FREE;
    case AnswerKind::kCollision: return CTAB_COLLISION;
    case AnswerKind::kOutside: return CTAB_E_OUTSIDE;
    case AnswerKind::kInvalid: return CTAB_E_INVALID;
  }
  return CTAB_E_INVALID;
}

// kUniform uniform queries inside the workspaces, a few outside, and
// kBoundary pairs of queries within 1e-9 m of the collision surface, one
// on each side (bisection between a free and a colliding uniform draw).
std::vector<Query> MakeQueries(const ExactChecker& checker) {
  constexpr int kUniform = 1000, kBoundary = 300;
  std::vector<Query> qs;
  uint64_t state = 20261223;
  std::vector<std::vector<double>> free_draws, hit_draws;
  while (static_cast<int>(qs.size()) < kUniform || free_draws.size() < kBoundary ||
         hit_draws.size() < kBoundary) {
    Query q;
    q.tcp = testing::RandomTcp(2, &state);
    q.status = ExactStatus(checker, q.tcp.data(), &q.pairs);
    (q.status == CTAB_COLLISION ? hit_draws : free_draws).push_back(q.tcp);
    if (static_cast<int>(qs.size()) < kUniform) qs.push_back(q);
  }
  for (int i = 0; i < 10; ++i) {
    Query q;
    q.tcp = {0.5 + 0.01 * i, 0, -0.7, 0, 0, -0.7};  // left robot beyond its x range
    q.status = ExactStatus(checker, q.tcp.data(), &q.pairs);
    qs.push_back(q);
  }
  for (int i = 0; i < kBoundary; ++i) {
    std::vector<double> lo = free_draws[i], hi = hit_draws[i], mid(6);
    while (true) {
      double gap = 0;
      for (int j = 0; j < 6; ++j) {
        mid[j] = 0.5 * (lo[j] + hi[j]);
        gap = std::max(gap, std::abs(hi[j] - lo[j]));
      }
      if (gap < 1e-9) break;
      uint64_t p;
      (ExactStatus(checker, mid.data(), &p) == CTAB_COLLISION ? hi : lo) = mid;
    }
    for (const std::vector<double>* side : {&lo, &hi}) {
      Query q;
      q.tcp = *side;
      q.status = ExactStatus(checker, q.tcp.data(), &q.pairs);
      q.boundary_free_side = side == &lo;
      qs.push_back(q);
    }
  }
  return qs;
}

struct Tally {
  int asked = 0, unanswered = 0, differ = 0, differ_boundary_free = 0;
  int missed = 0;  // served free where the exact model collides
  std::string first, first_unanswered;
};

// Asks every query over DDS (a deadline of seconds: this is about the
// answers, not their timing) and compares with the exact model.
Tally AskAll(Client* client, const std::vector<Query>& qs) {
  Tally t;
  for (const Query& q : qs) {
    ++t.asked;
    auto r = client->Query(q.tcp.data(), 2, nullptr, 5s);
    if (!r.ok() || r->status == CTAB_DDS_UNKNOWN) {
      if (t.unanswered++ == 0) {
        t.first_unanswered = "query " + std::to_string(t.asked - 1) + " of " +
                             std::to_string(qs.size()) +
                             (r.ok() ? ", seq " + std::to_string(r->seq) : r.status().ToString());
      }
      continue;
    }
    const uint64_t pairs = r->status == CTAB_COLLISION ? r->pairs : 0;
    if (r->status != q.status || pairs != q.pairs) {
      ++t.differ;
      if (r->status == CTAB_FREE && q.status == CTAB_COLLISION) ++t.missed;
      if (q.boundary_free_side) ++t.differ_boundary_free;
      if (t.first.empty()) {
        t.first = "status " + std::to_string(r->status) + " pairs " + std::to_string(pairs) +
                  ", exact " + std::to_string(q.status) + " pairs " + std::to_string(q.pairs);
      }
    }
  }
  return t;
}

class ExactServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::UseProcessTag();
    dir_ = testing::ScratchDir("ctab_dds_exact", /*per_test=*/false);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Builds configs/two_delta.yaml with --cells `cells`; the table's path.
  std::string Build(const std::string& cells) {
    const std::string table = (dir_ / (cells + ".ctab")).string();
    ChildProcess build({Bin("builder/tools/ctab-build"), "build", config_, "-o", table, "--cells",
                        cells, "--quiet"},
                       (dir_ / ("build_" + cells + ".log")).string());
    EXPECT_EQ(build.Wait(), 0) << "ctab-build build --cells " << cells;
    return table;
  }

  // Serves `table` on `domain` and asks every query.
  Tally Serve(const std::string& table, int domain, const std::vector<Query>& qs) {
    const std::string d = std::to_string(domain);
    ChildProcess server({Bin("runtime/tools/ctab"), "serve", "--cell", "two_delta", "--table",
                         table, "--domain", d, "--config", testing::LoopbackConfig()},
                        (dir_ / ("serve_" + d + ".log")).string());
    EXPECT_TRUE(server.running());
    ClientOptions co;
    co.cell = "two_delta";
    co.dds = {domain, testing::LoopbackConfig()};
    co.log = false;
    auto client = Client::Connect(co);
    EXPECT_TRUE(client.ok());
    if (!client.ok()) return {};
    EXPECT_TRUE((*client)->WaitForService(20s).ok());
    // Until the server has its table (it loads it before it answers).
    for (int i = 0; i < 200; ++i) {
      auto r = (*client)->Query(qs[0].tcp.data(), 2, nullptr, 1s);
      if (r.ok() && r->status >= 0) break;
      std::this_thread::sleep_for(100ms);
    }
    Tally t = AskAll(client->get(), qs);
    EXPECT_EQ(server.Terminate(), 0);
    return t;
  }

  const std::string config_ = std::string(CTAB_SOURCE_DIR) + "/configs/two_delta.yaml";
  fs::path dir_;
};

TEST_F(ExactServiceTest, ThreeValuedTableAnswersAsTheExactModel) {
  auto config = LoadCellConfig(config_);
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  const ExactChecker checker = MakeExactChecker(*config);
  const std::vector<Query> qs = MakeQueries(checker);
  int collide = 0;
  for (const Query& q : qs) collide += q.status == CTAB_COLLISION;
  ASSERT_GT(collide, 300);                    // the boundary's colliding sides at least
  ASSERT_GT(static_cast<int>(qs.size()) - collide, 1000);

  const std::string three = Build("three");
  Tally t = Serve(three, 191, qs);
  EXPECT_EQ(t.asked, static_cast<int>(qs.size()));
  EXPECT_EQ(t.unanswered, 0) << "first: " << t.first_unanswered;
  EXPECT_EQ(t.differ, 0) << "first: " << t.first;
  EXPECT_EQ(t.missed, 0);

  // Control: the two-valued table is conservative, not exact.
  const std::string two = Build("two");
  Tally c = Serve(two, 192, qs);
  EXPECT_EQ(c.unanswered, 0) << "first: " << c.first_unanswered;
  EXPECT_GT(c.differ_boundary_free, 0);
  EXPECT_EQ(c.missed, 0);  // its differences are false alarms only
}

}  // namespace
}  // namespace ctab::dds
