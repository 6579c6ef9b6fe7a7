#include "builder/swept/elbow_arc.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ctab {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kSplit = 4;  // sub-boxes per axis

// Rounds a positive half width up by a few ulps.
inline double Up(double y) { return y + (std::abs(y) * 4.5e-16 + 1e-300); }

}  // namespace

bool ElbowArcOver(const DeltaRobot& robot, int i, const TcpBox& cell, ElbowArc* out) {
  bool any = false;
  double ref = 0, lo = 0, hi = 0, slack = 0;
  for (int x = 0; x < kSplit; ++x) {
    for (int y = 0; y < kSplit; ++y) {
      for (int z = 0; z < kSplit; ++z) {
        TcpBox q;
        const int idx[3] = {x, y, z};
        for (int j = 0; j < 3; ++j) {
          const double w = cell.hi[j] - cell.lo[j];
          q.lo[j] = idx[j] == 0 ? cell.lo[j] : cell.lo[j] + w * (double(idx[j]) / kSplit);
          q.hi[j] = idx[j] + 1 == kSplit ? cell.hi[j]
                                         : cell.lo[j] + w * (double(idx[j] + 1) / kSplit);
        }
        const ElbowBounds b = ElbowAngleBounds(robot, i, q);
        if (!b.reachable) continue;  // no TCP of q is reachable: no body there
        if (b.full || !std::isfinite(b.frame_slack)) return false;
        const double blo = b.lo, bhi = b.hi;
        if (!any) {
          ref = 0.5 * (blo + bhi);
          lo = blo;
          hi = bhi;
          any = true;
        } else {
          // Each interval shifted by a multiple of 2 pi to lie within pi of
          // the first one's middle.
          const double shift = 2 * kPi * std::round((ref - 0.5 * (blo + bhi)) / (2 * kPi));
          lo = std::min(lo, blo + shift);
          hi = std::max(hi, bhi + shift);
        }
        slack = std::max(slack, b.frame_slack);
      }
    }
  }
  if (!any || !(hi - lo < kPi)) return false;
  out->mid = 0.5 * (lo + hi);
  out->half_width = Up(0.5 * (hi - lo));
  out->frame_slack = slack;
  return true;
}

}  // namespace ctab
