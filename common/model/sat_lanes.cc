#include "common/model/sat_lanes.h"

#include "common/model/sat.h"
#include "common/model/sat_lanes_kernel.h"

namespace ctab {

uint32_t ObbOverlapLanesSse2(const SatLaneJob* jobs, int n, double r_epsilon,
                             double t_epsilon) noexcept {
  return sat_lanes::Run<sat_lanes::Sse2>(jobs, n, r_epsilon, t_epsilon);
}

bool SatLanesHaveAvx() noexcept {
  static const bool avx = __builtin_cpu_supports("avx");
  return avx;
}

uint32_t ObbOverlapLanesWithEpsilon(const SatLaneJob* jobs, int n, double r_epsilon,
                                    double t_epsilon) noexcept {
  return SatLanesHaveAvx() ? ObbOverlapLanesAvx(jobs, n, r_epsilon, t_epsilon)
                           : ObbOverlapLanesSse2(jobs, n, r_epsilon, t_epsilon);
}

uint32_t ObbOverlapLanes(const SatLaneJob* jobs, int n) noexcept {
  return ObbOverlapLanesWithEpsilon(jobs, n, kSatEpsilon, kSatEpsilon);
}

}  // namespace ctab
