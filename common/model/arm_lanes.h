// The lower-arm boxes of DeltaRobot::ArmBody (docs/cell-model.md Sections 2
// and 3) for several arms at once, one arm per SIMD lane (AVX where the CPU
// has it, else SSE2, the x86-64 baseline), so that the arms' latency
// chains (four square roots and ten divisions each) share instructions.
//
// Why the bits are ArmBody's: every lane performs ArmBody's IEEE
// operations (+ - * / sqrt, abs, max and compares, all correctly rounded
// or exact) on ArmBody's operands in ArmBody's order, including Eigen's
// order for dot products ((x0 y0 + x1 y1) + x2 y2) and the cross product,
// and the model is compiled without fused multiply-add (-ffp-contract=off,
// common/model/CMakeLists.txt). A lane that meets one of ArmBody's rare
// branches (rho == 0, or |v| <= 1e-12) is flagged and recomputed by
// ArmBody itself. arm_lanes_test holds the lanes to ArmBody bit for bit
// over millions of TCPs, reachable, unreachable and near-singular.
//
// Plain data only (no Eigen): the kernel is header-independent of the
// model's classes, so the test can instantiate it with other lane types.
#ifndef CTAB_COMMON_MODEL_ARM_LANES_H_
#define CTAB_COMMON_MODEL_ARM_LANES_H_

#include <cstdint>

namespace ctab {

// What ArmBody reads of one arm of one robot, each value computed as
// ArmBody computes it (a product or difference of two config values gives
// the same bits whether computed once or per call).
struct ArmConstants {
  double e_B[3];            // e_i in B
  double e_W[3];            // e_i in W (a direction)
  double t_W[3];            // t_i in W (a direction)
  double actuator_W[3];     // A_i in W (a point)
  double plate_minus_base;  // plate_radius - base_radius
  double upper;             // upper_arm
  double upper_sq;          // upper_arm * upper_arm
  double lower_sq;          // lower_arm * lower_arm
  double two_upper;         // 2.0 * upper_arm
  double plate;             // plate_radius
  double lower;             // lower_arm
  double half_lower;        // 0.5 * lower_arm
  double half_width;        // 0.5 * lower_arm_width
  double rod;               // rod_radius
};

// One arm to compute: its constants, the TCP in B and in W (p_W =
// X_WB * p_B), and where its box goes (an Obb's storage: centre, axes
// column-major, half extents).
struct ArmLaneJob {
  const ArmConstants* arm;
  const double* p_B;
  const double* p_W;
  double* center;
  double* axes;
  double* half;
};

// The most jobs one ArmBoxLanes call takes.
inline constexpr int kMaxArmLaneJobs = 32;

// Computes the boxes of jobs[0..n) (1 <= n <= kMaxArmLaneJobs). Bit 2j of
// the result: job j's arm reaches its TCP (ArmBody's test); bit 2j + 1:
// it reaches but met a rare branch, and the caller computes its box with
// ArmBody. Every job's box is written; it is ArmBody's box only if the arm
// reaches and met no rare branch.
// On AVX lanes (four arms per instruction) if the CPU has AVX, else on
// SSE2 lanes (two); both give ArmBody's bits.
uint64_t ArmBoxLanes(const ArmLaneJob* jobs, int n) noexcept;

// The two paths alone, for tests. ArmBoxLanesAvx REQUIRES ArmLanesHaveAvx().
uint64_t ArmBoxLanesSse2(const ArmLaneJob* jobs, int n) noexcept;
uint64_t ArmBoxLanesAvx(const ArmLaneJob* jobs, int n) noexcept;
bool ArmLanesHaveAvx() noexcept;

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_ARM_LANES_H_
