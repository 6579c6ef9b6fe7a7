// Conservative advancement: the argument.
//
// Notation as in docs/cell-model.md Sections 2 to 4. A motion moves every
// TCP on a straight line, p(s) = from + s (to - from), s in [0, 1], so
// |dp/ds| = l, the robot's travel (in B; the mount is rigid, so speeds in W
// are the same). We prove that pair k is apart at every s of a stretch
// [s0, s1] by steps: at s_k we compute the exact bodies, a certified gap g
// between every body of one robot and every body of the other, and a bound
// V on how fast (per unit s) any point of each body can move over a window
// [s_k, e]; the pair is then apart on [s_k, s_k + g / (V_a + V_b)].
//
// (1) Gap. For boxes A, B and any unit direction n, the gap along n,
//     min_{y in B} n.y - max_{x in A} n.x (or the same with A and B
//     swapped), is a lower bound on their distance. We take the largest over
//     the 15 axes of the separating axis test: the face normals of both boxes
//     and the normalised cross products of their edges, skipping cross
//     products shorter than 1e-6 (any axis gives a valid bound; skipping
//     only loses tightness). The formulas are those of sat.cc in the frame
//     of A (R = A^T B, T = A^T (c_B - c_A)), divided by |a_i x b_j| =
//     sqrt(R_i1j^2 + R_i2j^2) for edges.
//     Rounding: the boxes' axes are orthonormal to a few ulp, and every
//     number entering an axis test is a sum of at most ~12 products of
//     magnitude at most M = |T|_1 + sum of half extents; the computed gap is
//     within ~20 eps M / |L| of the true gap along the true unit axis of the
//     computed boxes. We subtract 1e-12 (M + 1 m) / |L| (over 200 times that).
//     The search may stop at the first axis whose gap gives the body pair
//     a step beyond the window (g / V >= e - s_k in (4)'s terms): the pair
//     then does not limit the step, so the steps are those of the full
//     search. It starts at the axis that decided last for the body pair.
//
// (2) Speed of a body. A box at s is x(xi, s) = c + sum_k xi_k h_k a_k,
//     |xi_k| <= 1. If |dx/ds| <= V for every xi, the box at s' lies within
//     V |s' - s| of the box at s and back (Hausdorff distance), so every
//     support, and every gap along a fixed n, changes by at most
//     (V_a + V_b) |s' - s|.
//     - Tool: c = p + center, fixed axes and extents: V = l.
//     - Lower arm i: c = (E + P) / 2, axes (u, v, n), extents
//       (L/2 + (w/2)|tu| + r, (w/2) sigma + r, r), sigma = sqrt(1 - tu^2).
//       P' = p', so |P'| = l. The elbow: differentiating the loop
//       condition |E - P|^2 = L^2, i.e. U^2 - 2 U rho cos(th + psi) + |d|^2
//       - L^2 = 0, gives th' = -(P - E).p' / (U rho sin(th + psi)), and
//       rho |sin(th + psi)| = sqrt(rho^2 - K^2) on the elbow-out branch, so
//       |E'| = U |th'| <= l L / sqrt(G), G = rho^2 - K^2 (kappa = L /
//       sqrt(G) blows up at the reach limit, G = 0). The branch is smooth
//       where G > 0 (atan2's cut only shifts th by 2 pi; E is periodic).
//       u = (P - E) / L: |u'| <= l (1 + kappa) / L. tu = t_i.u = t_i.p / L
//       exactly (t_i is orthogonal to A_i, e_i and z), so |tu'| <= |t_i.p'| /
//       L = l_t / L and |tu| <= tau, the bound of |t_i.p| / L over the
//       window. v = q / |q| with q = t_i - tu u, |q| = sigma: |v'| <= |q'| /
//       sigma <= (|tu'| + tau |u'|) / sigma_min; n = u x v: |n'| <= |u'| +
//       |v'|. The rod's part of x is exact: c + xi_1 (L/2) u = ((1 - xi_1)
//       E + (1 + xi_1) P) / 2 (u = (P - E) / L), whose derivative is a
//       convex combination of E' and P', so at most l max(1, kappa). Writing
//       the rest of h_1 as (w/2)|tu| + r, h_2 v = (w/2) q + r v (the sigma
//       cancels) and h_3 n = r n, and differentiating each term:
//         |x'| <= l max(1, kappa) + w |tu'| + (w tau + 2 r) |u'| + 2 r |v'|.
//       |tu| is not differentiable at 0 but is 1-Lipschitz in tu, which is
//       all the bound uses. (Bounding c' and (L/2) u' apart instead gives
//       l (1 + kappa) for the rod's part: up to twice the step's speed.)
//
// (3) kappa over a window. The window's TCPs lie in the box spanned by
//     p(s_k) and p(e). Over it a = d.e_i, b = d.z and c = d.t_i = p.t_i
//     range over intervals (projections of the box); X = rho^2 = a^2 + b^2
//     and Y = c^2 over intervals too (a and b depend on different
//     coordinates, so X's interval is exact; the (X, Y) range lies in the
//     product). G = X - ((X + Y + U^2 - L^2) / (2U))^2 has Hessian
//     -(1 / 2U^2) [[1, 1], [1, 1]], so it is concave, and its minimum over
//     the product box is at one of its four corners. If that minimum is not
//     positive (the window may reach the reach limit) the window is cut by 8
//     and tried again.
//     Rounding: the box is padded by 1e-12 (1 m + |from| + |to|) per axis
//     (p(s) is computed with a few ulp of error); G's minimum is lowered by
//     1e-12 (1 + X_hi + K_hi^2) m^2 (the corner formula's error is under 20
//     eps of that); kappa, tau, l, l_t and V are rounded up by a relative
//     1e-12 or 1e-9, sigma down by 1e-12.
//
// (4) Reserves. The argument is about the real-number bodies of the model
//     on the real segment; the exact check evaluates floating-point bodies
//     at a floating-point p(s). Both differ from the real ones by the
//     rounding of the bodies, which is at most a few eps per metre of the
//     lengths involved, amplified near the reach limit by 1 / sin(alpha)
//     (the elbow from sqrt(1 - (K/rho)^2)), i.e. by kappa rho / L. We
//     reserve delta = 1e-13 (S + S^2 / L) (1 + kappa) per robot, S the sum
//     of its lengths, |mount| and its largest workspace and tool
//     coordinates (over 20 times the bound). Finally the exact check calls
//     boxes that are within its SAT epsilon of touching colliding
//     (docs/cell-model.md Section 4): the pair is apart in the exact model
//     if the floating-point boxes are at least kGapFloor = kCellPad = 1e-9 m
//     apart (the same reliance as 6.3's step 3, with the same pad).
//     So a step is Delta = (g - delta_a - delta_b - kGapFloor) / (V_a + V_b),
//     body pair by body pair, shrunk by a relative 1e-9 and 4 eps for the
//     rounding of s + Delta; a gap at or below the reserves ends the proof
//     (the caller answers collision).
//
// (5) Work. Every step (also one whose window was cut) uses one of the
//     motion's kMaxMotionSteps; with none left the proof fails: bounded
//     work, and never `free` on a shortcut.
//
// (6) Probes. Steps shrink as the gap closes, and towards a contact they
//     shrink without end, so a colliding motion would run to the step cap.
//     After kProbeAfter (and 4 kProbeAfter) short steps of one stretch, the
//     exact check is run at s + 2^i dt (i = 1..kProbes, dt the last step,
//     at most s = 1): if the pair collides there, a point of the motion
//     collides in the exact model and the answer is collision. Before the
//     first step of a pair the exact check (with the table's cell bounds,
//     ExactFallback::Collisions) is run at the motion's ends too, s = 1
//     and, if the proof starts there, s = 0: most colliding motions collide
//     at an end, and the one at s = 1 would otherwise be reached only after
//     the steps have shrunk towards it. A probe only ever ends a proof as
//     failed (the answer the cap would give), never proves anything, so it
//     cannot make a motion free.
#include "runtime/src/motion_advance.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <new>
#include <vector>

#include "common/model/exact_check.h"
#include "runtime/src/exact_fallback.h"

namespace ctab::rt {
namespace {

constexpr double kGapFloor = 1e-9;       // m: the exact check's SAT band, with room (4)
constexpr double kAxisReserve = 1e-12;   // relative, per axis test (1)
constexpr double kMinAxisLength = 1e-6;  // shorter cross products are skipped (1)
constexpr double kMinStartWindow = 1.0 / 32;  // of the motion
constexpr int kProbeAfter = 16;  // short steps of one stretch before probing (6)
constexpr int kProbes = 7;
constexpr int kAxes = 15;  // of the separating axis test (1)
static_assert(kAdvanceBodies == kMaxBodies);

// Per robot: what the speed bound needs, in B.
struct RobotMotionModel {
  double U = 0, L = 0, w = 0, r = 0;
  double D = 0;  // plate_radius - base_radius
  double C = 0;  // U^2 - L^2
  double ex[3], ey[3], tx[3], ty[3];
  double delta_unit = 0;  // 1e-13 (S + S^2 / L): delta = delta_unit (1 + kappa)
  int tools = 0;
};

// The certified gap of (1) between boxes a and b: a lower bound on their
// distance (negative if no axis separates them). Axes are tried from
// *hint (the one that decided last time for this body pair) on, and the
// search stops at the first axis whose gap reaches `enough` (returned
// then; any axis's gap is a lower bound, and one that reaches `enough`
// does not limit the step, so the rest would change nothing). Otherwise
// the largest over the 15 axes, as in (1); *hint gets the axis returned.
double CertifiedGap(const Obb& a, const Obb& b, double enough, uint8_t* hint) noexcept {
  const Eigen::Matrix3d R = a.axes.transpose() * b.axes;
  const Eigen::Vector3d T = a.axes.transpose() * (b.center - a.center);
  const Eigen::Vector3d& ea = a.half;
  const Eigen::Vector3d& eb = b.half;
  const Eigen::Matrix3d AbsR = R.cwiseAbs();
  const double reserve = kAxisReserve * (T.cwiseAbs().sum() + ea.sum() + eb.sum() + 1.0);
  // Axis k: 0..2 the faces of a, 3..5 those of b, 6 + 3 i + j the edge
  // cross product a_i x b_j (-inf when shorter than kMinAxisLength).
  auto axis = [&](int k) -> double {
    if (k < 3) {
      const double rb = eb[0] * AbsR(k, 0) + eb[1] * AbsR(k, 1) + eb[2] * AbsR(k, 2);
      return std::abs(T[k]) - ea[k] - rb - reserve;
    }
    if (k < 6) {
      const int j = k - 3;
      const double s = T[0] * R(0, j) + T[1] * R(1, j) + T[2] * R(2, j);
      const double ra = ea[0] * AbsR(0, j) + ea[1] * AbsR(1, j) + ea[2] * AbsR(2, j);
      return std::abs(s) - eb[j] - ra - reserve;
    }
    const int i = (k - 6) / 3, j = (k - 6) % 3;
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    const double len2 = R(i1, j) * R(i1, j) + R(i2, j) * R(i2, j);
    if (!(len2 >= kMinAxisLength * kMinAxisLength)) return -INFINITY;
    const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
    const double s = T[i2] * R(i1, j) - T[i1] * R(i2, j);
    const double ra = ea[i1] * AbsR(i2, j) + ea[i2] * AbsR(i1, j);
    const double rb = eb[j1] * AbsR(i, j2) + eb[j2] * AbsR(i, j1);
    return (std::abs(s) - ra - rb - reserve) / std::sqrt(len2);
  };
  const int first = *hint < kAxes ? *hint : 0;
  double best = -INFINITY;
  int best_k = first;
  const double g0 = axis(first);
  if (g0 >= enough) return g0;
  if (g0 > best) best = g0;
  for (int k = 0; k < kAxes; ++k) {
    if (k == first) continue;
    const double g = axis(k);
    if (g > best) {
      best = g;
      best_k = k;
      if (g >= enough) break;
    }
  }
  *hint = static_cast<uint8_t>(best_k);
  return best;
}

double SqLo(double lo, double hi) { return lo > 0 ? lo * lo : hi < 0 ? hi * hi : 0.0; }
double SqHi(double lo, double hi) { return std::max(lo * lo, hi * hi); }

// The speed bounds of (2) and (3) for robot m over the window whose TCPs
// lie between p0 and p1 (3 each), the robot's whole travel being dp:
// speed[b] per body (arms 0..2, then tools) and *delta, the reserve of (4).
// False if the window may reach the reach limit (or |t.p| >= L).
bool WindowSpeeds(const RobotMotionModel& m, const double* p0, const double* p1,
                  const double* dp, double pad, double* speed, double* delta) noexcept {
  double mid[3], half[3];
  for (int k = 0; k < 3; ++k) {
    const double lo = std::min(p0[k], p1[k]) - pad, hi = std::max(p0[k], p1[k]) + pad;
    mid[k] = 0.5 * (lo + hi);
    half[k] = 0.5 * (hi - lo) + pad;  // the halving and the mid's rounding
  }
  const double l = std::sqrt(dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]) * (1 + 1e-12);
  double kappa_max = 0;
  for (int i = 0; i < 3; ++i) {
    const double ac = m.ex[i] * mid[0] + m.ey[i] * mid[1] + m.D;
    const double ar = std::abs(m.ex[i]) * half[0] + std::abs(m.ey[i]) * half[1] + pad;
    const double cc = m.tx[i] * mid[0] + m.ty[i] * mid[1];
    const double cr = std::abs(m.tx[i]) * half[0] + std::abs(m.ty[i]) * half[1] + pad;
    const double b_lo = mid[2] - half[2], b_hi = mid[2] + half[2];
    const double x_lo = SqLo(ac - ar, ac + ar) + SqLo(b_lo, b_hi);
    const double x_hi = SqHi(ac - ar, ac + ar) + SqHi(b_lo, b_hi);
    const double y_lo = SqLo(cc - cr, cc + cr), y_hi = SqHi(cc - cr, cc + cr);
    double g = INFINITY;
    for (const double x : {x_lo, x_hi}) {
      for (const double y : {y_lo, y_hi}) {
        const double K = (x + y + m.C) / (2 * m.U);
        g = std::min(g, x - K * K);
      }
    }
    const double k_hi = (x_hi + y_hi + std::abs(m.C)) / (2 * m.U);
    g -= 1e-12 * (1 + x_hi + k_hi * k_hi);
    if (!(g > 0)) return false;
    const double kappa = m.L / std::sqrt(g) * (1 + 1e-12);
    const double tau = (std::abs(cc) + cr) / m.L * (1 + 1e-12) + 1e-15;
    if (!(tau < 1)) return false;
    const double sigma = std::sqrt(1 - tau * tau) * (1 - 1e-12);
    const double lt = std::abs(m.tx[i] * dp[0] + m.ty[i] * dp[1]) * (1 + 1e-12);
    const double du = l * (1 + kappa) / m.L;
    const double dtu = lt / m.L;
    const double dv = (dtu + tau * du) / sigma;
    const double v = l * std::max(1.0, kappa) + m.w * dtu + (m.w * tau + 2 * m.r) * du +
                     2 * m.r * dv;
    speed[i] = v * (1 + 1e-9);
    kappa_max = std::max(kappa_max, kappa);
  }
  for (int t = 0; t < m.tools; ++t) speed[3 + t] = l * (1 + 1e-9);
  *delta = m.delta_unit * (1 + kappa_max);
  return true;
}

}  // namespace

struct MotionAdvance::Impl {
  explicit Impl(const ExactChecker& c) : checker(c) {
    for (const DeltaRobot& robot : c.robots()) {
      const RobotConfig& rc = robot.config();
      const DeltaGeometry& g = rc.geometry;
      RobotMotionModel m;
      m.U = g.upper_arm;
      m.L = g.lower_arm;
      m.w = g.lower_arm_width;
      m.r = g.rod_radius;
      m.D = g.plate_radius - g.base_radius;
      m.C = m.U * m.U - m.L * m.L;
      for (int i = 0; i < 3; ++i) {
        m.ex[i] = robot.e(i).x();
        m.ey[i] = robot.e(i).y();
        m.tx[i] = robot.t(i).x();
        m.ty[i] = robot.t(i).y();
      }
      double s = g.base_radius + g.upper_arm + g.lower_arm + g.plate_radius + g.lower_arm_width +
                 g.rod_radius;
      double far = 0;
      for (int k = 0; k < 3; ++k) {
        s += std::abs(rc.mount.position[k]);
        far = std::max({far, std::abs(rc.workspace.min[k]), std::abs(rc.workspace.max[k])});
      }
      for (const ToolBox& tool : rc.tools) {
        for (int k = 0; k < 3; ++k) {
          far = std::max(far, std::abs(tool.center[k]) + tool.half_extents[k]);
        }
      }
      s += 2 * far;
      m.delta_unit = 1e-13 * (s + s * s / m.L);
      m.tools = static_cast<int>(rc.tools.size());
      robots.push_back(m);
    }
  }
  const ExactChecker& checker;
  std::vector<RobotMotionModel> robots;
};

MotionAdvance::MotionAdvance(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MotionAdvance::~MotionAdvance() = default;

std::unique_ptr<MotionAdvance> MotionAdvance::Create(const ExactChecker& checker) {
  try {
    return std::unique_ptr<MotionAdvance>(new MotionAdvance(std::make_unique<Impl>(checker)));
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

bool MotionAdvance::BodySpeedsForTesting(int r, const double* p0, const double* p1,
                                         const double* dp, double* speed) const noexcept {
  double delta;
  return WindowSpeeds(impl_->robots[r], p0, p1, dp, 0.0, speed, &delta);
}

bool MotionAdvance::CollidesAhead(int k, const double* from, const double* to, double s,
                                  double dt) const noexcept {
  const ExactChecker& c = impl_->checker;
  const int n = c.robot_count();
  double tcp[3 * 64];
  if (n > 64) return false;
  for (int i = 1; i <= kProbes; ++i) {
    const double at = std::min(1.0, s + std::ldexp(dt, i));
    for (int j = 0; j < 3 * n; ++j) tcp[j] = from[j] + at * (to[j] - from[j]);
    if (c.PairState(k, tcp) == 1) return true;
    if (at >= 1.0) break;
  }
  return false;
}

bool MotionAdvance::ProveFreeOwnScratch(int k, const double* from, const double* to, double s0,
                                        double s1, AdvanceState* state) const noexcept {
  MotionScratch own;
  state->scratch = &own;
  const bool apart = ProveFree(k, from, to, s0, s1, state);
  state->scratch = nullptr;
  return apart;
}

bool MotionAdvance::ProveFree(int k, const double* from, const double* to, double s0, double s1,
                              AdvanceState* state) const noexcept {
  // Without the motion's scratch, one for this call alone (in a frame of
  // its own: the caller's scratch is not doubled on the stack).
  if (state->scratch == nullptr) return ProveFreeOwnScratch(k, from, to, s0, s1, state);
  const ExactChecker& c = impl_->checker;
  const RobotPair& pair = c.pairs()[k];
  const int ids[2] = {pair.a, pair.b};
  s1 = std::min(s1, 1.0);
  if (state->proven_to >= s1) return true;
  if (!state->hints_set) {  // set on first use: most motions never get here
    std::memset(state->axis_hint, 0, sizeof state->axis_hint);
    state->hints_set = true;
  }
  double s = std::max(0.0, s0);
  if (state->proven_to >= s) {
    s = state->proven_to;  // continues the stretch proven so far
  } else {
    // A new stretch: a window over it, and not below kMinStartWindow, so a
    // stretch as short as a group of crossings does not start the window
    // (which only doubles per step) from nothing.
    state->window = std::max(s1 - s, kMinStartWindow);
  }
  double dp[2][3], pad[2];
  for (int r = 0; r < 2; ++r) {
    const double* f = from + 3 * ids[r];
    const double* t = to + 3 * ids[r];
    double mag = 1.0;
    for (int j = 0; j < 3; ++j) {
      dp[r][j] = t[j] - f[j];
      mag += std::abs(f[j]) + std::abs(t[j]);
    }
    pad[r] = 1e-12 * mag;
  }
  // (6): the motion's ends, once per pair before its first step (`from`
  // only if the proof starts there: a later stretch's pair is free at s =
  // 0, in a free cell).
  if (!state->ends_checked && state->exact != nullptr && end_checks_ && k < 64) {
    state->ends_checked = true;
    const uint64_t bit = uint64_t{1} << k;
    if (s == 0 && state->exact->Collisions(from, state->cells_from, bit) != 0) return false;
    if (state->exact->Collisions(to, state->cells_to, bit) != 0) return false;
  }
  int short_steps = 0;
  // The bodies live in the motion's scratch (motion_advance.h): at s = 0
  // each robot's are computed once for all its pairs, and a BodySet is
  // built (its boxes value-initialised, over 1 KiB) only when first used;
  // Bodies overwrites every box it reports.
  static_assert(sizeof(BodySet) <= MotionScratch::kSlotBytes && alignof(BodySet) <= 64);
  MotionScratch& sc = *state->scratch;
  while (true) {
    double p0[2][3];
    for (int r = 0; r < 2; ++r) {
      for (int j = 0; j < 3; ++j) p0[r][j] = from[3 * ids[r] + j] + s * dp[r][j];
    }
    // Start slots of the robots at s = 0 (-1: not kept), their bodies.
    int slot[2] = {-1, -1};
    const BodySet* bodies[2];
    for (int r = 0; r < 2; ++r) {
      const int i = ids[r] % MotionScratch::kStartSlots;
      if (s == 0 && (sc.tag_[i] < 0 || sc.tag_[i] == ids[r]) && (r == 0 || slot[0] != i)) {
        slot[r] = i;
        if (sc.tag_[i] < 0) {
          sc.tag_[i] = ids[r];
          sc.speeds_[i].e = -1;
        }
      }
      BodySet* set;
      if (slot[r] >= 0) {
        set = reinterpret_cast<BodySet*>(sc.start_[slot[r]]);
        if ((sc.have_ >> slot[r]) & 1u) {
          bodies[r] = set;
          continue;
        }
        new (set) BodySet;
      } else {
        if (!sc.moving_built_) {
          new (sc.moving_[0]) BodySet;
          new (sc.moving_[1]) BodySet;
          sc.moving_built_ = true;
        }
        set = reinterpret_cast<BodySet*>(sc.moving_[r]);
      }
      if (!c.robots()[ids[r]].Bodies(Eigen::Vector3d(p0[r][0], p0[r][1], p0[r][2]), set)) {
        if (slot[r] >= 0) sc.tag_[slot[r]] = -1;  // not kept: built afresh next time
        return false;  // unreachable: no model to prove anything with
      }
      if (slot[r] >= 0) sc.have_ |= 1u << slot[r];
      bodies[r] = set;
    }
    double next = s;
    while (true) {
      if (*state->steps_left <= 0) return false;
      --*state->steps_left;
      const double e = std::min(1.0, s + state->window);
      double speed[2][kMaxBodies], delta[2];
      bool ok = true;
      for (int r = 0; r < 2 && ok; ++r) {
        MotionScratch::Speeds* kept = slot[r] >= 0 ? &sc.speeds_[slot[r]] : nullptr;
        if (kept != nullptr && kept->e == e) {
          std::memcpy(speed[r], kept->speed, sizeof kept->speed);
          delta[r] = kept->delta;
          continue;
        }
        double p1[3];
        for (int j = 0; j < 3; ++j) p1[j] = from[3 * ids[r] + j] + e * dp[r][j];
        ok = WindowSpeeds(impl_->robots[ids[r]], p0[r], p1, dp[r], pad[r], speed[r], &delta[r]);
        if (ok && kept != nullptr) {
          kept->e = e;
          kept->delta = delta[r];
          std::memcpy(kept->speed, speed[r], sizeof kept->speed);
        }
      }
      if (!ok) {
        state->window *= 0.125;
        if (!(state->window > 1e-12)) return false;
        continue;
      }
      const double reach = e - s;
      const double reserves = delta[0] + delta[1] + kGapFloor;
      double dt = INFINITY;
      for (int i = 0; i < bodies[0]->count; ++i) {
        for (int j = 0; j < bodies[1]->count; ++j) {
          const double v = (speed[0][i] + speed[1][j]) * speed_scale_;
          // A gap this large gives the body pair a step beyond the window
          // (g / v >= reach below, with room for the rounding), so it does
          // not limit the step: the gap search may stop there.
          const double enough =
              full_gap_ ? INFINITY : (reach * v + reserves) * (1 + 1e-12) + 1e-300;
          const double g =
              CertifiedGap(bodies[0]->body[i], bodies[1]->body[j], enough,
                           &state->axis_hint[i * kAdvanceBodies + j]) -
              delta[0] - delta[1] - kGapFloor;
          if (!(g > 0)) return false;
          if (v > 0) dt = std::min(dt, g / v);
        }
      }
      if (dt >= reach) {
        next = e;  // the whole window: its speed bound holds up to e
        state->window *= 2;
      } else {
        next = s + (dt * (1 - 1e-9) - 4 * DBL_EPSILON);
        state->window = 2 * dt;
        ++short_steps;
      }
      break;
    }
    if (!(next > s)) return false;  // no progress left to make
    if (short_steps == kProbeAfter || short_steps == 4 * kProbeAfter) {
      if (CollidesAhead(k, from, to, next, next - s)) return false;
    }
    state->proven_to = next;
    if (next >= s1) return true;
    s = next;
  }
}

}  // namespace ctab::rt
