#include "common/model/sat_lanes.h"

#include <limits>

#include "common/model/pretest.h"
#include "common/model/sat.h"
#include "common/model/sat_lanes_kernel.h"

namespace ctab {

uint32_t ObbLanesSse2(const SatLaneJob* jobs, int n, double r_epsilon, double t_epsilon,
                      double aabb_apart) noexcept {
  return sat_lanes::Run<sat_lanes::Sse2>(jobs, n, r_epsilon, t_epsilon, aabb_apart);
}

bool SatLanesHaveAvx() noexcept {
  static const bool avx = __builtin_cpu_supports("avx");
  return avx;
}

uint32_t ObbLanes(const SatLaneJob* jobs, int n, double r_epsilon, double t_epsilon,
                  double aabb_apart) noexcept {
  return SatLanesHaveAvx() ? ObbLanesAvx(jobs, n, r_epsilon, t_epsilon, aabb_apart)
                           : ObbLanesSse2(jobs, n, r_epsilon, t_epsilon, aabb_apart);
}

uint32_t ObbOverlapLanes(const SatLaneJob* jobs, int n) noexcept {
  return ObbLanes(jobs, n, kSatEpsilon, kSatEpsilon, std::numeric_limits<double>::infinity());
}

uint32_t BodyPairsMeetLanes(const SatLaneJob* jobs, int n) noexcept {
  return ObbLanes(jobs, n, kSatEpsilon, kSatEpsilon, kAabbApart);
}

}  // namespace ctab
