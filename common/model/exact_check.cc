#include "common/model/exact_check.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

#include "common/model/pretest.h"
#include "common/model/sat.h"
#include "common/model/sat_lanes.h"
#include "common/grid.h"

namespace ctab {
namespace {

// Sets bit i of *mask, or *truncated if i does not fit in 64 bits.
void SetBit(uint64_t* mask, int i, bool* truncated) {
  if (i < 64) {
    *mask |= uint64_t{1} << i;
  } else {
    *truncated = true;
  }
}

// The body pairs of `rows` (bit j of rows[i]: body i of a against body j
// of b; every body they name is computed) in the order of the full check.
// kAll: every pair, without reading a mask (the full check's own loop,
// instantiated apart so that it pays nothing for the masks).
template <bool kAll>
bool CollidesImpl(const BodySet& a, const BodySet& b, const uint16_t* rows, unsigned need_b) {
  // Half widths of each body's world AABB (pretest.h).
  Eigen::Vector3d reach_b[kMaxBodies];
  if constexpr (kAll) {
    for (int j = 0; j < b.count; ++j) reach_b[j] = AabbReach(b.body[j]);
  } else {
    for (unsigned m = need_b; m != 0; m &= m - 1) {
      const int j = std::countr_zero(m);
      reach_b[j] = AabbReach(b.body[j]);
    }
  }
  for (int i = 0; i < a.count; ++i) {
    if (!kAll && rows[i] == 0) continue;
    const Eigen::Vector3d reach_a = AabbReach(a.body[i]);
    // The AABB pre-test, then the SAT, of body i of a and body j of b.
    auto meet = [&](int j) {
      if (AabbsApart(a.body[i], reach_a, b.body[j], reach_b[j])) return false;
      return ObbOverlap(a.body[i], b.body[j]);
    };
    if constexpr (kAll) {
      for (int j = 0; j < b.count; ++j) {
        if (meet(j)) return true;
      }
    } else {
      for (unsigned m = rows[i]; m != 0; m &= m - 1) {
        if (meet(std::countr_zero(m))) return true;
      }
    }
  }
  return false;
}

bool Collides(const BodySet& a, const BodySet& b, const uint16_t* rows, unsigned need_b) {
  return CollidesImpl<false>(a, b, rows, need_b);
}

bool Collides(const BodySet& a, const BodySet& b) {
  return CollidesImpl<true>(a, b, nullptr, 0);
}

// The box as the SAT lanes read it: its 15 doubles in a row.
static_assert(sizeof(Obb) == 15 * sizeof(double) && offsetof(Obb, axes) == 3 * sizeof(double) &&
              offsetof(Obb, half) == 12 * sizeof(double));
const double* LaneBox(const Obb& box) { return box.center.data(); }

// Collides(*a[i], *b[i], rows[i], ...) as bit i for i < n (n <= 64), in
// SAT lanes: bit i is the OR of the BodyPairsMeetLanes bits of the body
// pairs rows[i] names (each the pre-test then ObbOverlap, as Collides tests
// a pair; sat_lanes.h), which is Collides' answer. First the first kFirst
// body pairs of every i, then the rest of those not known to collide by
// then (a pair that collides needs no more tests). rows[i] == nullptr: i
// is not tested (bit 0). Every body rows[i] names must be computed.
uint64_t CollidesLanes(const BodySet* const* a, const BodySet* const* b,
                       const uint16_t* const* rows, int n) noexcept {
  constexpr int kFirst = 2;
  SatLaneJob jobs[kMaxSatLaneJobs];
  int job_pair[kMaxSatLaneJobs];
  uint64_t hit = 0;
  int queued = 0;
  auto test = [&] {
    const uint32_t meet = BodyPairsMeetLanes(jobs, queued);
    for (int j = 0; j < queued; ++j) hit |= uint64_t{meet >> j & 1u} << job_pair[j];
    queued = 0;
  };
  // Where each i's next body pair is: row[i], and the bits of that row not
  // queued yet.
  int row[64];
  unsigned rest[64];
  // Queues up to `limit` more body pairs of i, in Collides' order.
  auto queue = [&](int i, int limit) {
    while (row[i] < a[i]->count) {
      if (rest[i] == 0) {
        if (++row[i] < a[i]->count) rest[i] = rows[i][row[i]];
        continue;
      }
      if (limit-- == 0) return;
      if (queued == kMaxSatLaneJobs) {
        test();
        if (hit >> i & 1) return;  // i collides
      }
      jobs[queued] = {LaneBox(a[i]->body[row[i]]), LaneBox(b[i]->body[std::countr_zero(rest[i])])};
      job_pair[queued++] = i;
      rest[i] &= rest[i] - 1;
    }
  };
  for (int i = 0; i < n; ++i) {
    if (rows[i] == nullptr) continue;
    row[i] = 0;
    rest[i] = rows[i][0];
    queue(i, kFirst);
  }
  if (queued > 0) test();
  for (int i = 0; i < n; ++i) {
    if (rows[i] != nullptr && !(hit >> i & 1)) queue(i, kMaxBodies * kMaxBodies);
  }
  if (queued > 0) test();
  return hit;
}

}  // namespace

ExactChecker::ExactChecker(const CellConfig& config, std::vector<RobotPair> pairs)
    : config_(config), pairs_(std::move(pairs)) {
  robots_.reserve(config_.robots.size());
  for (const RobotConfig& r : config_.robots) robots_.emplace_back(r);
}

uint32_t ExactChecker::AllBodies(const int* robots, int count, const double* tcp,
                                 BodySet* const* sets) const noexcept {
  if (count <= 0) return 0;
  constexpr int kMax = kMaxArmLaneJobs / 3;
  Eigen::Vector3d p_B[kMax], p_W[kMax];
  ArmRequest arms[kMaxArmLaneJobs];
  for (int s = 0; s < count; ++s) {
    const DeltaRobot& robot = robots_[robots[s]];
    const double* p = tcp + 3 * robots[s];
    p_B[s] = Eigen::Vector3d(p[0], p[1], p[2]);
    p_W[s] = robot.X_WB() * p_B[s];
    for (int i = 0; i < 3; ++i) arms[3 * s + i] = {&robot, i, &p_B[s], &p_W[s], &sets[s]->body[i]};
  }
  // GCC cannot see that the loop above wrote arms[0..3 count) (count >= 1).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  const uint32_t reach = DeltaRobot::ArmBodies(arms, 3 * count);
#pragma GCC diagnostic pop
  uint32_t out = 0;
  for (int s = 0; s < count; ++s) {
    if ((reach >> (3 * s) & 7) != 7) continue;
    const DeltaRobot& robot = robots_[robots[s]];
    const int tools = robot.body_count() - 3;
    for (int j = 0; j < tools; ++j) robot.ToolBody(j, p_W[s], &sets[s]->body[3 + j]);
    sets[s]->count = robot.body_count();
    out |= 1u << s;
  }
  return out;
}

int ExactChecker::PairState(int k, const double* tcp) const noexcept {
  const RobotPair& pair = pairs_[k];
  // Per thread, so that a check does not initialise 2 x 11 boxes (a large
  // share of its cost) each time; AllBodies writes every box it counts.
  thread_local BodySet storage_a, storage_b;
  const int robots[2] = {pair.a, pair.b};
  BodySet* const sets[2] = {&storage_a, &storage_b};
  if (AllBodies(robots, 2, tcp, sets) != 3) return -1;
  return Collides(storage_a, storage_b) ? 1 : 0;
}

bool ExactChecker::EnsureBodies(const int* robots, const unsigned* need, const int* slots,
                                int count, const double* tcp, BodyCache* cache) const noexcept {
  Eigen::Vector3d p_B[2], p_W[2];
  ArmRequest arms[6];
  unsigned missing[2];
  int n = 0;
  for (int s = 0; s < count; ++s) {
    missing[s] = need[s] & ~unsigned{cache->have_[slots[s]]};
    if (missing[s] == 0) continue;
    const int r = robots[s];
    const DeltaRobot& robot = robots_[r];
    p_B[s] = Eigen::Vector3d(tcp[3 * r], tcp[3 * r + 1], tcp[3 * r + 2]);
    p_W[s] = robot.X_WB() * p_B[s];
    BodySet& set = cache->sets_[slots[s]];
    for (unsigned m = missing[s]; m != 0; m &= m - 1) {
      const int i = std::countr_zero(m);
      if (i < 3) {
        arms[n++] = {&robot, i, &p_B[s], &p_W[s], &set.body[i]};
      } else {
        robot.ToolBody(i - 3, p_W[s], &set.body[i]);
      }
    }
  }
  if (n > 0 && DeltaRobot::ArmBodies(arms, n) != (1u << n) - 1) return false;
  for (int s = 0; s < count; ++s) {
    if (missing[s] == 0) continue;
    cache->sets_[slots[s]].count = robots_[robots[s]].body_count();
    cache->have_[slots[s]] = static_cast<uint16_t>(cache->have_[slots[s]] | missing[s]);
  }
  return true;
}

int ExactChecker::PairState(int k, const double* tcp, const BodyPairMask& mask,
                            BodyCache* cache) const noexcept {
  if (mask.need_a == 0) return 0;  // no body pair to test: apart
  const RobotPair& pair = pairs_[k];
  // Robots beyond the cached ones use a per-side slot, recomputed per call.
  auto slot = [&](int r, int side) {
    if (r < kMaxCachedRobots) return r;
    cache->have_[kMaxCachedRobots + side] = 0;
    return kMaxCachedRobots + side;
  };
  const int robots[2] = {pair.a, pair.b};
  const unsigned need[2] = {mask.need_a, mask.need_b};
  const int slots[2] = {slot(pair.a, 0), slot(pair.b, 1)};
  // Every body the mask names is computed before any test, so an
  // unreachable TCP answers -1 as in the full check.
  if (!EnsureBodies(robots, need, slots, 2, tcp, cache)) return -1;
  return Collides(cache->sets_[slots[0]], cache->sets_[slots[1]], mask.rows.data(), mask.need_b)
             ? 1
             : 0;
}

void ExactChecker::PairStates(int k, const double* const* tcps, const BodyPairMask* masks,
                              int n, int* states) const noexcept {
  const RobotPair& pair = pairs_[k];
  const int robots[2] = {pair.a, pair.b};
  // Per thread, as in PairState: no boxes initialised per call. Every box
  // a mask names is written below before Collides reads it.
  thread_local BodySet sets[kMaxPairStates][2];
  Eigen::Vector3d p_B[kMaxPairStates][2], p_W[kMaxPairStates][2];
  ArmRequest arms[kMaxArmLaneJobs];
  int owner[kMaxArmLaneJobs];  // the query of each request
  bool reach[kMaxPairStates];
  int m = 0;
  auto flush = [&] {
    const uint32_t ok = DeltaRobot::ArmBodies(arms, m);
    for (int j = 0; j < m; ++j) {
      if (!(ok >> j & 1)) reach[owner[j]] = false;
    }
    m = 0;
  };
  for (int q = 0; q < n; ++q) {
    reach[q] = true;
    const BodyPairMask& mask = masks[q];
    if (mask.need_a == 0) continue;  // no body pair to test: apart
    const unsigned need[2] = {mask.need_a, mask.need_b};
    for (int s = 0; s < 2; ++s) {
      const DeltaRobot& robot = robots_[robots[s]];
      const double* t = tcps[q] + 3 * robots[s];
      p_B[q][s] = Eigen::Vector3d(t[0], t[1], t[2]);
      p_W[q][s] = robot.X_WB() * p_B[q][s];
      BodySet& set = sets[q][s];
      set.count = robot.body_count();
      for (unsigned bits = need[s]; bits != 0; bits &= bits - 1) {
        const int i = std::countr_zero(bits);
        if (i < 3) {
          if (m == kMaxArmLaneJobs) flush();
          arms[m] = {&robot, i, &p_B[q][s], &p_W[q][s], &set.body[i]};
          owner[m++] = q;
        } else {
          robot.ToolBody(i - 3, p_W[q][s], &set.body[i]);
        }
      }
    }
  }
  if (m > 0) flush();
  // Collides for every query whose mask names a body pair and whose arms
  // all reach, in lanes (CollidesLanes: most that collide do so at their
  // first body pairs, and one that collides needs no more tests).
  const BodySet* a[kMaxPairStates];
  const BodySet* b[kMaxPairStates];
  const uint16_t* rows[kMaxPairStates];
  for (int q = 0; q < n; ++q) {
    a[q] = &sets[q][0];
    b[q] = &sets[q][1];
    rows[q] = masks[q].need_a != 0 && reach[q] ? masks[q].rows.data() : nullptr;
  }
  // GCC cannot see that the loop above wrote every entry CollidesLanes
  // reads (i < n; a[i] and b[i] only where rows[i] is not null).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  const uint64_t hit = CollidesLanes(a, b, rows, n);
#pragma GCC diagnostic pop
  for (int q = 0; q < n; ++q) {
    const BodyPairMask& mask = masks[q];
    if (mask.need_a == 0) {
      states[q] = 0;
    } else if (!reach[q]) {
      states[q] = -1;  // as PairState: every named body before any test
    } else {
      states[q] = hit >> q & 1 ? 1 : 0;
    }
  }
}

void ExactChecker::QueryPairStates(const double* tcp, const int* ks, const BodyPairMask* masks,
                                   int n, int* states) const noexcept {
  // The bodies of each robot that some mask names.
  unsigned need[kMaxCachedRobots] = {};
  for (int i = 0; i < n; ++i) {
    if (masks[i].need_a == 0) continue;
    const RobotPair& pair = pairs_[ks[i]];
    if (pair.a >= kMaxCachedRobots || pair.b >= kMaxCachedRobots) {
      // Robots beyond the cached ones: one pair at a time.
      thread_local BodyCache cache;
      cache.Reset();
      for (int j = 0; j < n; ++j) states[j] = PairState(ks[j], tcp, masks[j], &cache);
      return;
    }
    need[pair.a] |= masks[i].need_a;
    need[pair.b] |= masks[i].need_b;
  }
  // Per thread, as in PairState: no boxes initialised per call. Every box
  // a mask names is written below before it is tested.
  thread_local BodySet sets[kMaxCachedRobots];
  Eigen::Vector3d p_B[kMaxCachedRobots], p_W[kMaxCachedRobots];
  ArmRequest arms[kMaxArmLaneJobs];
  int owner[kMaxArmLaneJobs];  // the robot of each request
  // Bit i of lost[r]: arm i of robot r cannot reach its TCP.
  unsigned lost[kMaxCachedRobots] = {};
  int m = 0;
  auto flush = [&] {
    const uint32_t ok = DeltaRobot::ArmBodies(arms, m);
    for (int j = 0; j < m; ++j) {
      if (!(ok >> j & 1)) lost[owner[j]] |= 1u << arms[j].arm;
    }
    m = 0;
  };
  const int robots = std::min(robot_count(), kMaxCachedRobots);
  for (int r = 0; r < robots; ++r) {
    if (need[r] == 0) continue;
    const DeltaRobot& robot = robots_[r];
    p_B[r] = Eigen::Vector3d(tcp[3 * r], tcp[3 * r + 1], tcp[3 * r + 2]);
    p_W[r] = robot.X_WB() * p_B[r];
    BodySet& set = sets[r];
    set.count = robot.body_count();
    for (unsigned bits = need[r]; bits != 0; bits &= bits - 1) {
      const int i = std::countr_zero(bits);
      if (i < 3) {
        if (m == kMaxArmLaneJobs) flush();
        arms[m] = {&robot, i, &p_B[r], &p_W[r], &set.body[i]};
        owner[m++] = r;
      } else {
        robot.ToolBody(i - 3, p_W[r], &set.body[i]);
      }
    }
  }
  if (m > 0) flush();
  // As PairState: -1 if an arm the mask names cannot reach its TCP (every
  // named body before any test), else Collides, in lanes.
  const BodySet* a[64];
  const BodySet* b[64];
  const uint16_t* rows[64];
  bool reach[64];
  for (int i = 0; i < n; ++i) {
    rows[i] = nullptr;
    reach[i] = true;
    if (masks[i].need_a == 0) continue;  // no body pair to test: apart
    const RobotPair& pair = pairs_[ks[i]];
    reach[i] = (masks[i].need_a & lost[pair.a]) == 0 && (masks[i].need_b & lost[pair.b]) == 0;
    a[i] = &sets[pair.a];
    b[i] = &sets[pair.b];
    if (reach[i]) rows[i] = masks[i].rows.data();
  }
  // GCC cannot see that the loop above wrote every entry CollidesLanes
  // reads (i < n; a[i] and b[i] only where rows[i] is not null).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  const uint64_t hit = CollidesLanes(a, b, rows, n);
#pragma GCC diagnostic pop
  for (int i = 0; i < n; ++i) {
    if (masks[i].need_a == 0) {
      states[i] = 0;
    } else if (!reach[i]) {
      states[i] = -1;
    } else {
      states[i] = hit >> i & 1 ? 1 : 0;
    }
  }
}

bool ExactChecker::PairCollides(int k, const double* tcp) const noexcept {
  return PairState(k, tcp) == 1;
}

ExactAnswer ExactChecker::Check(const double* tcp) const noexcept {
  ExactAnswer answer;
  const int n = robot_count();
  for (int i = 0; i < 3 * n; ++i) {
    if (!std::isfinite(tcp[i])) {
      answer.kind = AnswerKind::kInvalid;
      return answer;
    }
  }
  // Kinds are decided on every robot and pair; the masks name the first 64
  // (Format marks the rest), so a big cell never loses a collision.
  bool outside = false;
  for (int r = 0; r < n; ++r) {
    const WorkspaceBox& ws = robots_[r].config().workspace;
    for (int k = 0; k < 3; ++k) {
      // AxisGrid::Contains is the closed-box test the tables use.
      const AxisGrid axis(ws.min[k], ws.max[k], config_.grid[k]);
      if (!axis.Contains(tcp[3 * r + k])) {
        outside = true;
        SetBit(&answer.outside_mask, r, &answer.truncated);
      }
    }
  }
  if (outside) {
    answer.kind = AnswerKind::kOutside;
    return answer;
  }
  bool unreachable = false, collision = false;
  if (n <= kMaxCachedRobots) {
    // Constructs only the n sets used: a std::array of kMaxCachedRobots
    // would initialise ~16 KB of boxes per query (most of its cost).
    union Storage {
      Storage() {}
      ~Storage() {}
      BodySet sets[kMaxCachedRobots];
    } storage;
    static_assert(std::is_trivially_destructible_v<BodySet>);
    BodySet* bodies = storage.sets;
    for (int r = 0; r < n; ++r) new (&bodies[r]) BodySet;
    // All robots' arms side by side, as many robots per call as fit.
    constexpr int kChunk = kMaxArmLaneJobs / 3;
    for (int r0 = 0; r0 < n; r0 += kChunk) {
      const int count = std::min(kChunk, n - r0);
      int robots[kChunk];
      BodySet* sets[kChunk];
      for (int s = 0; s < count; ++s) {
        robots[s] = r0 + s;
        sets[s] = &bodies[r0 + s];
      }
      const uint32_t reach = AllBodies(robots, count, tcp, sets);
      for (int s = 0; s < count; ++s) {
        if (reach >> s & 1) continue;
        unreachable = true;
        SetBit(&answer.unreachable_mask, r0 + s, &answer.truncated);
      }
    }
    if (!unreachable) {
      // Each body's pre-test reach once, the pre-test of every body pair,
      // and the SAT of those it leaves in lanes (ObbOverlapLanes).
      Eigen::Vector3d reach[kMaxCachedRobots][kMaxBodies];
      for (int r = 0; r < n; ++r) {
        for (int i = 0; i < bodies[r].count; ++i) reach[r][i] = AabbReach(bodies[r].body[i]);
      }
      SatLaneJob jobs[kMaxSatLaneJobs];
      size_t job_pair[kMaxSatLaneJobs];
      int queued = 0;
      auto test = [&] {
        const uint32_t meet = ObbOverlapLanes(jobs, queued);
        for (int j = 0; j < queued; ++j) {
          if (!(meet >> j & 1)) continue;
          collision = true;
          SetBit(&answer.pair_mask, static_cast<int>(job_pair[j]), &answer.truncated);
        }
        queued = 0;
      };
      for (size_t k = 0; k < pairs_.size(); ++k) {
        const int ra = pairs_[k].a, rb = pairs_[k].b;
        const BodySet& a = bodies[ra];
        const BodySet& b = bodies[rb];
        for (int i = 0; i < a.count; ++i) {
          for (int j = 0; j < b.count; ++j) {
            if (AabbsApart(a.body[i], reach[ra][i], b.body[j], reach[rb][j])) continue;
            if (queued == kMaxSatLaneJobs) test();
            jobs[queued] = {LaneBox(a.body[i]), LaneBox(b.body[j])};
            job_pair[queued++] = k;
          }
        }
      }
      if (queued > 0) test();
    }
  } else {
    Eigen::Vector3d theta;
    for (int r = 0; r < n; ++r) {
      if (!robots_[r].InverseKinematics(Eigen::Vector3d(tcp[3 * r], tcp[3 * r + 1], tcp[3 * r + 2]),
                                        &theta)) {
        unreachable = true;
        SetBit(&answer.unreachable_mask, r, &answer.truncated);
      }
    }
    if (!unreachable) {
      for (size_t k = 0; k < pairs_.size(); ++k) {
        if (PairCollides(static_cast<int>(k), tcp)) {
          collision = true;
          SetBit(&answer.pair_mask, static_cast<int>(k), &answer.truncated);
        }
      }
    }
  }
  if (unreachable) {
    answer.kind = AnswerKind::kInvalid;
    answer.pair_mask = 0;
  } else {
    answer.kind = collision ? AnswerKind::kCollision : AnswerKind::kFree;
  }
  return answer;
}

std::string ExactChecker::Format(const ExactAnswer& answer) const {
  std::vector<std::string> names;
  switch (answer.kind) {
    case AnswerKind::kFree:
      return FormatAnswer(AnswerKind::kFree, names);
    case AnswerKind::kCollision:
      for (size_t k = 0; k < pairs_.size() && k < 64; ++k) {
        if (answer.pair_mask >> k & 1) {
          names.push_back(robots_[pairs_[k].a].name() + "-" + robots_[pairs_[k].b].name());
        }
      }
      if (answer.truncated) names.push_back("...");  // pairs beyond the 64 the mask names
      return FormatAnswer(AnswerKind::kCollision, names);
    case AnswerKind::kOutside:
      for (int r = 0; r < robot_count() && r < 64; ++r) {
        if (answer.outside_mask >> r & 1) names.push_back(robots_[r].name());
      }
      if (answer.truncated) names.push_back("...");
      return FormatAnswer(AnswerKind::kOutside, names);
    case AnswerKind::kInvalid:
      break;
  }
  if (answer.unreachable_mask == 0)
    return FormatAnswer(AnswerKind::kInvalid, names, "non-finite TCP");
  std::string reason = "unreachable";
  for (int r = 0; r < robot_count() && r < 64; ++r) {
    if (answer.unreachable_mask >> r & 1) reason += " " + robots_[r].name();
  }
  if (answer.truncated) reason += " ...";
  return FormatAnswer(AnswerKind::kInvalid, names, reason);
}

}  // namespace ctab
