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

#include <cstdint>
#include <memory>

namespace ctab {
class ExactChecker;
}

namespace ctab::rt {

// The advancement steps one ctab_query_motion may take over all its pairs.
// A motion that needs more answers collision (never free).
inline constexpr int kMaxMotionSteps = 256;

// Where the advancement of one pair stands along its motion: the parameter
// s in [0, 1] up to which the pair is proven apart, the window length the
// next speed bound is taken over, and the steps left for the whole motion
// (shared by every pair of the motion).
// The most bodies of one robot (kMaxBodies of common/model/obb.h).
inline constexpr int kAdvanceBodies = 11;
struct AdvanceState {
  double proven_to = -1;  // nothing proven yet
  double window = 1;
  int* steps_left = nullptr;
  // Per body pair (i, j) at i * kAdvanceBodies + j: the separating axis
  // that decided its gap last (motion_advance.cc (1)), tried first. Only
  // speeds the search up; any value is correct. Set by ProveFree on its
  // first call (hints_set), so a motion that never needs it pays nothing.
  bool hints_set = false;
  uint8_t axis_hint[kAdvanceBodies * kAdvanceBodies];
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
  // 0.5 or 0 must let the tests find missed motions). Not thread-safe.
  void SetSpeedScaleForTesting(double scale) { speed_scale_ = scale; }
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
  // True if the exact check finds pair k colliding at one of the probes
  // ahead of s (motion_advance.cc (6)); dt: the last step.
  bool CollidesAhead(int k, const double* from, const double* to, double s,
                     double dt) const noexcept;
  struct Impl;
  explicit MotionAdvance(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  double speed_scale_ = 1.0;
  bool full_gap_ = false;
};

}  // namespace ctab::rt

#endif  // CTAB_RUNTIME_SRC_MOTION_ADVANCE_H_
