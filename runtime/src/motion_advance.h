// Conservative advancement of a motion through the boundary cells of a
// three-valued table: proves, with the exact model the table carries, that
// a pair of robots stays apart over a stretch of a straight motion, or gives
// up. The argument is in motion_advance.cc and docs/cell-model.md 6.5.
// Behind a small interface so that Eigen stays out of the runtime's other
// headers (compiled, like exact_fallback.cc, with hidden visibility).
//
// Thread safety: const methods may be called from any number of threads;
// ProveFree allocates nothing, locks nothing and throws nothing.
#ifndef CTAB_RUNTIME_SRC_MOTION_ADVANCE_H_
#define CTAB_RUNTIME_SRC_MOTION_ADVANCE_H_

#include <array>
#include <cstdint>
#include <memory>

namespace ctab {
class ExactChecker;
}

namespace ctab::rt {

class ExactFallback;

// The advancement steps one ctab_query_motion may take over all its pairs.
// A motion that needs more answers collision (never free).
inline constexpr int kMaxMotionSteps = 256;

// Where the advancement of one pair stands along its motion: the parameter
// s in [0, 1] up to which the pair is proven apart, the window length the
// next speed bound is taken over, and the steps left for the whole motion
// (shared by every pair of the motion).
// The most bodies of one robot (kMaxBodies of common/model/obb.h).
inline constexpr int kAdvanceBodies = 11;
class MotionScratch;
struct AdvanceState {
  double proven_to = -1;  // nothing proven yet
  double window = 1;
  int* steps_left = nullptr;
  // The motion's bodies at s = 0, shared by its pairs (null: ProveFree
  // keeps its own).
  MotionScratch* scratch = nullptr;
  // The table's exact model and every robot's cells of `from` and `to`
  // (Table::CellsOf), for the checks at the motion's ends
  // (motion_advance.cc (6)); null: no such checks. ends_checked: done for
  // this pair.
  const ExactFallback* exact = nullptr;
  const uint32_t* cells_from = nullptr;
  const uint32_t* cells_to = nullptr;
  bool ends_checked = false;
  // Per body pair (i, j) at i * kAdvanceBodies + j: the separating axis
  // that decided its gap last (motion_advance.cc (1)), tried first. Only
  // speeds the search up; any value is correct. Set by ProveFree on its
  // first call (hints_set), so a motion that never needs it pays nothing.
  bool hints_set = false;
  uint8_t axis_hint[kAdvanceBodies * kAdvanceBodies];
};

// Per motion, for all its pairs: each robot's bodies at s = 0 and its
// speed bounds over the last window [0, e] asked, computed once where the
// pairs of a robot start their proofs alike (a robot in three pairs would
// compute them three times). Also the bodies of the step under way. The
// same values as computed afresh (the same inputs: a robot's TCPs at s =
// 0 and its motion), so only the work changes. Its storage is left
// uninitialised and each slot built on first use (ProveFree), so a motion
// that never advances pays nothing. Robots share kStartSlots slots by
// index (a robot whose slot another holds recomputes). About 8.5 KiB, on
// the caller's stack. Not thread-safe: one per motion.
class MotionScratch {
 public:
  MotionScratch() { tag_.fill(-1); }
  MotionScratch(const MotionScratch&) = delete;
  MotionScratch& operator=(const MotionScratch&) = delete;

 private:
  friend class MotionAdvance;
  static constexpr int kStartSlots = 4;
  static constexpr int kSlotBytes = 1344;  // >= sizeof(BodySet): motion_advance.cc
  struct Speeds {
    double e;  // the window [0, e]; < 0: none kept
    double delta;
    double speed[kAdvanceBodies];
  };
  // Slot i: the start of robot tag_[i] (-1: none); have_ bit i its
  // bodies. Then the two bodies of the step under way (moving_built_:
  // built).
  std::array<int, kStartSlots> tag_;
  unsigned have_ = 0;
  bool moving_built_ = false;
  std::array<Speeds, kStartSlots> speeds_;
  alignas(64) unsigned char start_[kStartSlots][kSlotBytes];
  alignas(64) unsigned char moving_[2][kSlotBytes];
};

class MotionAdvance {
 public:
  // checker: the table's exact model (ExactFallback); must outlive this.
  // Null on allocation failure.
  static std::unique_ptr<MotionAdvance> Create(const ExactChecker& checker);
  ~MotionAdvance();

  // True if pair k of the checker is proven apart, in the exact model, at
  // every point of the motion from -> to (3 doubles per robot, base frames,
  // both inside every workspace) with parameter s in [s0, s1] (clamped to
  // [0, 1]). Continues from state->proven_to; false when the certified gap
  // is used up or the steps run out (the caller then answers collision).
  bool ProveFree(int k, const double* from, const double* to, double s0, double s1,
                 AdvanceState* state) const noexcept;

  // Test hook: multiplies every speed bound by `scale` (a negative control:
  // 0.5 or 0 must let the tests find missed motions) and, with end_checks
  // false, leaves out the checks at the motion's ends (motion_advance.cc
  // (6)), which catch most colliding motions whatever the bound. Not
  // thread-safe.
  void SetSpeedScaleForTesting(double scale, bool end_checks = true) {
    speed_scale_ = scale;
    end_checks_ = end_checks;
  }
  // Test hook: every gap searched over all 15 axes (no early stop), which
  // must give the same answers, proofs and step counts.
  void SetFullGapForTesting(bool full) { full_gap_ = full; }

  // Test hook: the speed bounds of motion_advance.cc (2) and (3) for robot
  // r over the window whose TCPs lie between p0 and p1 (3 each, B), the
  // robot's travel per unit s being dp: speed[b] per body (at most
  // kMaxBodies). False if the window may reach the reach limit.
  bool BodySpeedsForTesting(int r, const double* p0, const double* p1, const double* dp,
                            double* speed) const noexcept;

 private:
  // ProveFree with a scratch of its own for the call (state->scratch is
  // null, and null again after).
  [[gnu::noinline]] bool ProveFreeOwnScratch(int k, const double* from, const double* to,
                                             double s0, double s1,
                                             AdvanceState* state) const noexcept;
  // True if the exact check finds pair k colliding at one of the probes
  // ahead of s (motion_advance.cc (6)); dt: the last step.
  bool CollidesAhead(int k, const double* from, const double* to, double s,
                     double dt) const noexcept;
  struct Impl;
  explicit MotionAdvance(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  double speed_scale_ = 1.0;
  bool end_checks_ = true;
  bool full_gap_ = false;
};

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_MOTION_ADVANCE_H_
