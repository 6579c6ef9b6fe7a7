#include "common/model/arm_lanes.h"

#include "common/model/arm_lanes_kernel.h"

namespace ctab {

uint64_t ArmBoxLanesSse2(const ArmLaneJob* jobs, int n) noexcept {
  return arm_lanes::Run<arm_lanes::Sse2>(jobs, n);
}

bool ArmLanesHaveAvx() noexcept {
  static const bool avx = __builtin_cpu_supports("avx");
  return avx;
}

uint64_t ArmBoxLanes(const ArmLaneJob* jobs, int n) noexcept {
  return ArmLanesHaveAvx() ? ArmBoxLanesAvx(jobs, n) : ArmBoxLanesSse2(jobs, n);
}

}  // namespace ctab
