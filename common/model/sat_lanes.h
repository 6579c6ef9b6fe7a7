// The separating axis test of sat.h for several box pairs at once, one pair
// per SIMD lane (AVX where the CPU has it, else SSE2), so that the pairs a
// batch's boundary queries leave after the AABB pre-test share
// instructions instead of each running its own chain of data-dependent
// exits.
//
// Why the decisions are ObbOverlapWithEpsilon's: every lane performs its
// IEEE operations (+ - * and |x|, correctly rounded or exact) on its
// operands in its order, with Eigen's order for R = A^T B and
// T = A^T (c_b - c_a) ((x0 y0 + x1 y1) + x2 y2 per entry) and for
// |T|.sum() ((|T0| + |T1|) + |T2|), and the model is compiled without
// fused multiply-add (-ffp-contract=off, common/model/CMakeLists.txt).
// Each of the 15 comparisons is the ordered > of the scalar test (false on
// NaN), and a pair is separated if any of them holds, so the scalar test's
// early exits (it stops at the first separating axis) change nothing; the
// lanes stop early only once every lane is separated. sat_lanes_test
// holds the lanes to the scalar test, decision for decision and R, T bit
// for bit, over millions of random, near-touching, parallel and
// degenerate box pairs.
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

// The most jobs one ObbOverlapLanes call takes.
inline constexpr int kMaxSatLaneJobs = 32;

// Bit j: ObbOverlapWithEpsilon(a_j, b_j, r_epsilon, t_epsilon) for
// jobs[0..n) (1 <= n <= kMaxSatLaneJobs); ObbOverlapLanes uses kSatEpsilon
// for both, as ObbOverlap. On AVX lanes (four pairs per instruction) if the
// CPU has AVX, else on SSE2 lanes (two); both give the scalar decisions.
uint32_t ObbOverlapLanes(const SatLaneJob* jobs, int n) noexcept;
uint32_t ObbOverlapLanesWithEpsilon(const SatLaneJob* jobs, int n, double r_epsilon,
                                    double t_epsilon) noexcept;

// The two paths alone, for tests. The AVX one REQUIRES SatLanesHaveAvx().
uint32_t ObbOverlapLanesSse2(const SatLaneJob* jobs, int n, double r_epsilon,
                             double t_epsilon) noexcept;
uint32_t ObbOverlapLanesAvx(const SatLaneJob* jobs, int n, double r_epsilon,
                            double t_epsilon) noexcept;
bool SatLanesHaveAvx() noexcept;

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_SAT_LANES_H_
