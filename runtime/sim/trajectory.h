// Smooth point-to-point motions of a TCP for the simulated cell, in the
// world frame W (metres, seconds).
//
//   kArch: pick-and-place path from p0 to p1 over an arch: the time
//     scaling s(tau) is quintic (zero velocity and acceleration at both
//     ends); z follows lerp(z0, z1, s) plus a bump 4 s (1 - s) (z_top -
//     max(z0, z1)) that peaks at z_top half way; x and y follow a second
//     quintic over s in [0.15, 0.85], so the TCP lifts before it travels
//     and travels before it descends.
//   kLine: straight line p0 -> p1 with quintic time scaling (retreats).
//   kTrack: constant velocity v from p0 (following the conveyor while the
//     gripper closes or opens).
// Every path stays in the convex hull of p0, p1 and their z_top lifts, so
// it stays in a workspace box that contains those points.
#ifndef CTAB_RUNTIME_SIM_TRAJECTORY_H_
#define CTAB_RUNTIME_SIM_TRAJECTORY_H_

#include <algorithm>
#include <array>
#include <cmath>

namespace ctab::sim {

using Vec3 = std::array<double, 3>;

inline double Quintic(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

inline double Distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

struct Segment {
  enum Kind { kArch, kLine, kTrack, kStill };
  Kind kind = kStill;
  Vec3 p0{}, p1{};
  Vec3 v{};           // kTrack velocity
  double z_top = 0;   // kArch
  double duration = 0;

  // Position at time t in [0, duration] since the segment started (clamped).
  Vec3 At(double t) const {
    double tau = duration > 0 ? std::clamp(t / duration, 0.0, 1.0) : 1.0;
    Vec3 p{};
    switch (kind) {
      case kStill:
        return p0;
      case kTrack:
        for (int i = 0; i < 3; ++i) p[i] = p0[i] + v[i] * tau * duration;
        return p;
      case kLine: {
        double s = Quintic(tau);
        for (int i = 0; i < 3; ++i) p[i] = p0[i] + (p1[i] - p0[i]) * s;
        return p;
      }
      case kArch: {
        double s = Quintic(tau);
        double h = Quintic((s - 0.15) / 0.7);
        p[0] = p0[0] + (p1[0] - p0[0]) * h;
        p[1] = p0[1] + (p1[1] - p0[1]) * h;
        double lift = std::max(0.0, z_top - std::max(p0[2], p1[2]));
        p[2] = p0[2] + (p1[2] - p0[2]) * s + 4.0 * s * (1.0 - s) * lift;
        return p;
      }
    }
    return p0;
  }
  Vec3 End() const { return At(duration); }
};

// Duration of a point-to-point move of length d for a robot with peak TCP
// speed v_max: a quintic's peak speed is 1.875 d / T. The arch adds its
// vertical travel; a floor of 0.12 s keeps short hops from being jerky.
inline double MoveDuration(double d, double v_max) { return std::max(0.12, 1.875 * d / v_max); }

}  // namespace ctab::sim

#endif  // CTAB_RUNTIME_SIM_TRAJECTORY_H_
