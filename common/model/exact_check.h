// The exact collision check of docs/cell-model.md Section 4 on one configuration: inverse
// kinematics, bodies, and the SAT between every body pair of every pair of
// robots the cell checks. The reference every table is measured against.
#ifndef CTAB_COMMON_MODEL_EXACT_CHECK_H_
#define CTAB_COMMON_MODEL_EXACT_CHECK_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/model/cell.h"
#include "common/model/cell_bounds.h"
#include "common/model/delta_robot.h"
#include "common/query_text.h"
#include "common/status.h"

namespace ctab {

// Robots whose bodies Check() keeps on the stack (bigger cells recompute
// bodies per pair). Masks are 64 bits: they name the first 64 robots or
// pairs; the answer's kind always accounts for all of them.
inline constexpr int kMaxCachedRobots = 12;

// The most queries one ExactChecker::PairStates call takes.
inline constexpr int kMaxPairStates = 16;

// The bodies of one query's robots, each computed at most once, on
// demand, by ExactChecker::PairState's masked form: the robots a query's
// pairs share (four robots, six pairs) are mapped once. Reset() before
// each query. Slots beyond kMaxCachedRobots robots are recomputed per
// call. Not thread-safe: one per thread.
class BodyCache {
 public:
  void Reset() { have_.fill(0); }

 private:
  friend class ExactChecker;
  static constexpr int kSlots = kMaxCachedRobots + 2;  // + one per side of a pair beyond them
  std::array<uint16_t, kSlots> have_{};  // bit i: body i of the slot's robot is computed
  std::array<BodySet, kSlots> sets_;
};

struct RobotPair {
  int a = 0;  // robot indices, a < b
  int b = 1;
};

struct ExactAnswer {
  AnswerKind kind = AnswerKind::kFree;
  uint64_t pair_mask = 0;     // bit k: pair k of pairs() collides
  uint64_t outside_mask = 0;  // bit r: robot r's TCP is outside its workspace
  // kInvalid answers only: bit r: robot r's TCP is inside its workspace but
  // not reachable (the loader checks corners and grid corners, not every
  // point). kInvalid with no bit set: a non-finite coordinate.
  uint64_t unreachable_mask = 0;
  // Some robot or pair beyond index 63 is set (not representable in the
  // masks; Format prints "..." for it).
  bool truncated = false;
};

class ExactChecker {
 public:
  // Checks `pairs` (robot indices into config.robots, a < b; the builder
  // plans them with PlanPairs, a table stores them). REQUIRES: config
  // validated, pairs valid for it.
  ExactChecker(const CellConfig& config, std::vector<RobotPair> pairs);

  const std::vector<DeltaRobot>& robots() const { return robots_; }
  const std::vector<RobotPair>& pairs() const { return pairs_; }
  int body_count(int robot) const { return robots_[robot].body_count(); }
  int robot_count() const { return static_cast<int>(robots_.size()); }

  // tcp: 3 doubles per robot, config order, base frames. Never throws.
  // Precedence: a non-finite coordinate (kInvalid), then any TCP outside its
  // closed workspace box (kOutside, every such robot listed), then an
  // unreachable TCP (kInvalid), then kCollision / kFree.
  // Allocates nothing for up to kMaxCachedRobots robots. Each body's
  // pre-test reach is computed once, and the SAT of the body pairs the
  // pre-test leaves runs in lanes (ObbOverlapLanes: ObbOverlap's
  // decisions), so every pair's answer is the one PairState gives.
  ExactAnswer Check(const double* tcp) const noexcept;
  // True if pair k collides at these TCPs (no workspace check; false if
  // either TCP is unreachable: no bodies).
  bool PairCollides(int k, const double* tcp) const noexcept;
  // The same as 1 (collides), 0 (free) or -1 (a TCP is unreachable).
  // Allocates nothing.
  int PairState(int k, const double* tcp) const noexcept;
  // The same, computing only the bodies `mask` needs (in *cache, kept for
  // the query's other pairs) and testing only its body pairs. With
  // AllBodyPairs it is PairState(k, tcp); with a MeetingPairs mask of the
  // robots' cells (cell_bounds.h) it gives the same answer for every TCP
  // of those cells. An empty mask answers 0 without computing anything.
  int PairState(int k, const double* tcp, const BodyPairMask& mask,
                BodyCache* cache) const noexcept;
  // The masked PairState of pair k for n queries at once (n <=
  // kMaxPairStates): states[q] = PairState(k, tcps[q], masks[q], fresh
  // cache). The arms of all n queries are computed side by side, so the
  // lanes are full and the queries' latency chains overlap; ArmBodies gives
  // ArmBody's bits in any grouping, so every body is the one-query call's.
  // The body pairs the masks name are tested side by side too
  // (BodyPairsMeetLanes: the pre-test's and ObbOverlap's decisions), so
  // every state is the one-query call's. Allocates nothing.
  void PairStates(int k, const double* const* tcps, const BodyPairMask* masks, int n,
                  int* states) const noexcept;
  // The masked PairState of n pairs of one query (n <= 64): states[i] =
  // PairState(ks[i], tcp, masks[i], fresh cache). Each robot's bodies the
  // masks name are computed once, all arms side by side, and the body pairs
  // of all n pairs are tested side by side (BodyPairsMeetLanes), so every
  // state is the one-pair call's. Allocates nothing.
  void QueryPairStates(const double* tcp, const int* ks, const BodyPairMask* masks, int n,
                       int* states) const noexcept;

  // "free", "collision left-right", "outside left", "invalid <reason>", as
  // docs/cell-model.md Section 5.
  std::string Format(const ExactAnswer& answer) const;

 private:
  // Computes the bodies need[s] names of robot robots[s] into cache slot
  // slots[s] (those not computed yet), s < count <= 2, all arms side by
  // side; false if an arm cannot reach its TCP.
  bool EnsureBodies(const int* robots, const unsigned* need, const int* slots, int count,
                    const double* tcp, BodyCache* cache) const noexcept;
  // Every body of robots[0..count) (count <= kMaxArmLaneJobs / 3) into
  // *sets[s], all arms side by side. Bit s of the result: robots[s]
  // reaches its TCP (its set is then Bodies()).
  uint32_t AllBodies(const int* robots, int count, const double* tcp,
                     BodySet* const* sets) const noexcept;

  CellConfig config_;
  std::vector<DeltaRobot> robots_;
  std::vector<RobotPair> pairs_;
};

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_EXACT_CHECK_H_
