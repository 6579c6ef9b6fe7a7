// The exact check's body pair test (the AABB pre-test of pretest.h, then
// the separating axis test of sat.h) for several box pairs at once, one
// pair per SIMD lane (AVX where the CPU has it, else SSE2), so that the
// body pairs of a batch's boundary queries share instructions instead of
// each running its own chain of data-dependent exits.
//
// Why the decisions are the scalar ones (AabbsApart, ObbOverlapWithEpsilon):
// every lane performs their IEEE operations (+ - * and |x|, correctly
// rounded or exact) on their operands in their order, with Eigen's order
// where they use Eigen: for R = A^T B and T = A^T (c_b - c_a)
// ((x0 y0 + x1 y1) + x2 y2 per entry), for |T|.sum() ((|T0| + |T1|) + |T2|)
// and for AabbReach (pretest.h); and the model is compiled without fused
// multiply-add (-ffp-contract=off, common/model/CMakeLists.txt). Each
// comparison is the scalar ordered > (false on NaN), and a pair is apart
// if any of them holds, so the scalar tests' early exits (they stop at the
// first axis that separates) change nothing; the lanes stop early only
// once every lane is apart. sat_lanes_test holds the lanes to the scalar
// tests, decision for decision, and their terms (R, T, the slack, the
// reaches and the gap) bit for bit, over millions of random, near-touching,
// parallel and degenerate box pairs.
//
// Plain data only (no Eigen), as arm_lanes.h: the AVX kernel must not
// compile Eigen's inline functions for AVX.
#ifndef CTAB_COMMON_MODEL_SAT_LANES_H_
#define CTAB_COMMON_MODEL_SAT_LANES_H_

#include <cstdint>

namespace ctab {

// One pair to test, each box as the 15 consecutive doubles of an Obb's
// storage (obb.h): centre, axes column-major, half extents.
struct SatLaneJob {
  const double* a;
  const double* b;
};

// The most jobs one call takes.
inline constexpr int kMaxSatLaneJobs = 32;

// Bit j: ObbOverlap(a_j, b_j) for jobs[0..n) (1 <= n <= kMaxSatLaneJobs).
uint32_t ObbOverlapLanes(const SatLaneJob* jobs, int n) noexcept;
// Bit j: the exact check's test of body pair j: the AABB pre-test
// (!AabbsApart, pretest.h), then ObbOverlap.
uint32_t BodyPairsMeetLanes(const SatLaneJob* jobs, int n) noexcept;

// Both with explicit constants, for tests: bit j: no component of the
// pre-test's gap exceeds aabb_apart (+infinity: no pre-test), and
// ObbOverlapWithEpsilon(a_j, b_j, r_epsilon, t_epsilon). On AVX lanes (four
// pairs per instruction) if the CPU has AVX, else on SSE2 lanes (two); both
// give the scalar decisions. The AVX path REQUIRES SatLanesHaveAvx().
uint32_t ObbLanes(const SatLaneJob* jobs, int n, double r_epsilon, double t_epsilon,
                  double aabb_apart) noexcept;
uint32_t ObbLanesSse2(const SatLaneJob* jobs, int n, double r_epsilon, double t_epsilon,
                      double aabb_apart) noexcept;
uint32_t ObbLanesAvx(const SatLaneJob* jobs, int n, double r_epsilon, double t_epsilon,
                     double aabb_apart) noexcept;
bool SatLanesHaveAvx() noexcept;

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_SAT_LANES_H_
