// Cell-swept bodies: the argument.
//
// Notation as in docs/cell-model.md Sections 2 and 3, everything in the base frame B; the
// finished boxes are mapped to W by the rigid X_WB, which preserves
// containment. Let C be the TCP box (a grid cell grown by kCellPad) and p any
// REACHABLE TCP in C. We build, per body, a box that contains the body at p.
//
// (1) Split. C is cut into k^3 sub-boxes Q (k = SweptOptions::subdivisions)
//     whose union is C (shared edges are the same doubles, the last edge is
//     C's own upper bound). A box containing the body for every p in every Q
//     contains it for every p in C.
//
// (2) Elbow angle of arm i over Q. With d = p + (plate_radius - base_radius)
//     e_i, the numbers a = d.e_i, b = d.z, c = d.t_i are affine in p, so their
//     ranges over Q are the exact intervals of projecting Q; (e_i, z, t_i) is
//     orthonormal, so |d|^2 = a^2 + b^2 + c^2, and interval arithmetic on
//     K = (|d|^2 + l1^2 - l2^2) / (2 l1) and rho = sqrt(a^2 + b^2) gives
//     intervals that contain K(p) and rho(p) for every p in Q (the product of
//     the a, b, c intervals is a superset of their joint range). If rho > 0 on
//     Q, K/rho lies in [K]/[rho]. A reachable p has |K/rho| <= 1, so
//     intersecting with [-1, 1] loses no reachable p; if the intersection is
//     empty no p of Q is reachable and Q has no bodies at all. acos is
//     decreasing, so acos(K/rho) in [acos(hi), acos(lo)]. The angle
//     psi = atan2(b, a) over the rectangle [a] x [b]: a closed convex set
//     that misses the origin lies in an open half-plane through it, so its
//     directions form an arc shorter than pi containing the direction of the
//     rectangle's centre, and the arc's ends are directions of corners. We
//     measure each corner's angle relative to the centre's (atan2 of cross
//     and dot: in (-pi, pi) and never near its branch cut, since the arc is
//     shorter than pi) and take min and max. If the rectangle contains the
//     origin we use the whole circle. Then th = -psi - acos(K/rho) lies,
//     modulo 2 pi, in
//     [-psi_hi - acos_hi, -psi_lo - acos_lo]; only th mod 2 pi matters for
//     the elbow position.
//     Rounding: every interval operation (+, *, /, sqrt, squares and the box
//     projection) rounds its bounds outward (Down/Up below step at least one
//     ulp beyond the correctly rounded IEEE result), so the intervals are
//     rigorous. atan2, acos, cos and sin come from libm, accurate to a few
//     ulp (glibc documents <= 2 ulp for these); angles are <= 2 pi, so an ulp
//     is <= 8.9e-16 rad and the few evaluations that enter one endpoint err by
//     < 1e-14 rad. kAngleMargin = 4e-12 rad widens each endpoint by 400 times
//     that. It moves the elbow by at most l1 * 4e-12 m, which is negligible.
//
// (3) Supports. For a direction w, the support h_X(w) = max_{x in X} w.x.
//     - Elbow: E_i(p) lies on the arc A_i + l1 (cos th e_i - sin th z),
//       th in [th_lo, th_hi]. Its support is
//       w.A_i + l1 max_th (alpha cos th - beta sin th), alpha = w.e_i,
//       beta = w.z; the function is R cos(th - th*), R = |(alpha, beta)|,
//       so the maximum over the interval is R if th* lies in it (mod 2 pi;
//       tested as f(mid) >= R cos(half width), with a tolerance that only
//       admits more) and the larger endpoint value otherwise.
//     - Plate joint: P_i(p) = p + plate_radius e_i ranges over the box
//       Q + plate_radius e_i, whose support is the box support.
//
// (4) The lower-arm box at p (docs/cell-model.md Section 3) is the Minkowski sum of the
//     segment [E, P] (centre (E+P)/2, half length L/2 along u), the rectangle
//     {alpha u + beta v : |alpha| <= (w/2)|tu|, |beta| <= (w/2) sqrt(1-tu^2)}
//     and the cube of half size r in the frame (u, v, n). Its support in a
//     unit direction d is therefore
//       max(d.E, d.P) + (w/2)(|tu| |d.u| + sqrt(1-tu^2) |d.v|)
//                     + r (|d.u| + |d.v| + |d.n|).
//     Over p in Q: max(d.E, d.P) <= max(h_arc(d), h_Pbox(d)) (every point of
//     the segment is a convex combination of an E and a P, and the support
//     of a convex combination is at most the max of the supports). For the
//     other terms we bound, over Q, intervals of:
//       w.u for any w: u = (P - E)/L, so w.u lies in
//         [(-h_Pbox(-w) - h_arc(w)) / L, (h_Pbox(w) + h_arc(-w)) / L]
//         (the support of the Minkowski difference Pbox - arc), and in
//         [-|w|, |w|] since |u| = 1;
//       tu = t.u (w = t above; it is exactly t.p / L);
//       d.v = (d.t - tu (d.u)) / sqrt(1 - tu^2)  (v = (t - tu u)/sqrt(1-tu^2));
//       d.n = u.(t x d) / sqrt(1 - tu^2)        (n = u x v = u x t / sqrt(..));
//     by interval arithmetic, then tightened with (d.u)^2 + (d.v)^2 + (d.n)^2
//     = 1, and the rectangle term also by Cauchy-Schwarz:
//     |tu||d.u| + sqrt(1-tu^2)|d.v| <= sqrt((d.u)^2 + (d.v)^2)
//     = sqrt(1 - (d.n)^2). Upper bounds of products of non-negative factors
//     are products of upper bounds. The sum is an upper bound of the body's
//     support in d for every reachable p in Q.
//
// (5) The swept box of arm i uses fixed axes a_1, a_2, a_3 (the exact box's
//     axes at the cell centre, Gram-Schmidt orthonormalised). For each of the
//     six directions +-a_k the maximum over the sub-boxes of the bound in (4)
//     bounds the support of the body over C. A convex body lies in the slab
//     {x : -h(-a_k) <= a_k.x <= h(a_k)} of each axis, so in the box that is the
//     intersection of the three slabs; that box is the swept body.
//     It is then grown by kCellPad on every axis, which absorbs the rounding
//     of the support evaluations, of the box's own centre and extents, and of
//     the exact body a caller computes (all O(1e-15) m at the O(1) m scale of
//     a cell).
//
// (6) Tools translate with the TCP and do not rotate: the union of
//     {p + c + s : |s_k| <= h_k} over p in C is exactly the box with centre
//     mid(C) + c and half extents h + half(C); grown by kCellPad.
//
// (7) Floating point. The swept box must contain the body the exact model
//     COMPUTES (DeltaRobot::Bodies), whose angle, elbow and frame carry
//     rounding. Its elbow is the point at angle -(atan2(b, a) + acos(K/rho))
//     for ITS computed a, b and K/rho (Bodies_B evaluates the cosine and
//     sine of that angle algebraically, to a few ulp); we widen [a] by 1e-14
//     and [K/rho] by 1e-14 (1 + |d|^2/(l1 rho)), far above their rounding
//     (a few 1e-16 of the magnitudes involved; this also covers e_i and t_i
//     being unit vectors only to ~1e-16, so that a^2 + b^2 + c^2 is |d|^2 only
//     to that relative error), so the computed values lie in the intervals.
//     Its u = (P - E)/L is off unit length by what the angle error moves the
//     elbow; acos amplifies a ratio error by 1/sqrt(1 - x^2), so the bound
//     frame_slack grows near the reachability boundary (infinite at
//     |K/rho| = 1, where the unit-norm tightening and the clipping in (4)
//     are then skipped). On the shipped workspaces |K/rho| <= 0.85, so
//     frame_slack ~ 1e-13. Every other rounding (O(1e-15) m) is inside
//     kCellPad.
//
// Tightness: every interval above over-estimates a first-order quantity by
// a bounded factor, so the excess shrinks linearly with the sub-box size;
// what remains as k grows is the swing of the box's axes over the cell.
#include "builder/swept/swept_bodies.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#include <immintrin.h>
#endif

#include "common/grid.h"

namespace ctab {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// See (2) above: covers libm's error in atan2/acos with a factor of ~400.
constexpr double kAngleMargin = 4e-12;

// Outward rounding of a correctly rounded IEEE result y: the exact value
// lies within half an ulp of y, and ulp(y) <= 2^-52 |y|; subtracting
// 4.5e-16 |y| (about 2 ulp) and rounding moves at least 1.5 ulp down. The
// 1e-300 covers results near zero and subnormals.
inline double Down(double y) { return y - (std::abs(y) * 4.5e-16 + 1e-300); }
inline double Up(double y) { return y + (std::abs(y) * 4.5e-16 + 1e-300); }

struct Iv {
  double lo, hi;
};

inline Iv Add(Iv x, Iv y) { return {Down(x.lo + y.lo), Up(x.hi + y.hi)}; }
inline Iv Sub(Iv x, Iv y) { return {Down(x.lo - y.hi), Up(x.hi - y.lo)}; }
inline Iv Mul(Iv x, Iv y) {
  const double p1 = x.lo * y.lo, p2 = x.lo * y.hi, p3 = x.hi * y.lo, p4 = x.hi * y.hi;
  return {Down(std::min(std::min(p1, p2), std::min(p3, p4))),
          Up(std::max(std::max(p1, p2), std::max(p3, p4)))};
}
// REQUIRES: y.lo > 0.
inline Iv Div(Iv x, Iv y) {
  const double q1 = x.lo / y.lo, q2 = x.lo / y.hi, q3 = x.hi / y.lo, q4 = x.hi / y.hi;
  return {Down(std::min(std::min(q1, q2), std::min(q3, q4))),
          Up(std::max(std::max(q1, q2), std::max(q3, q4)))};
}
inline Iv Sqr(Iv x) {
  if (x.lo >= 0) return {Down(x.lo * x.lo), Up(x.hi * x.hi)};
  if (x.hi <= 0) return {Down(x.hi * x.hi), Up(x.lo * x.lo)};
  return {0.0, Up(std::max(x.lo * x.lo, x.hi * x.hi))};
}
inline Iv Sqrt(Iv x) {
  return {std::max(0.0, Down(std::sqrt(std::max(0.0, x.lo)))), Up(std::sqrt(std::max(0.0, x.hi)))};
}
inline Iv Clip(Iv x, double lo, double hi) { return {std::max(x.lo, lo), std::min(x.hi, hi)}; }
inline double AbsMax(Iv x) { return std::max(std::abs(x.lo), std::abs(x.hi)); }
// min over the interval of x^2 (0 if it contains 0).
inline double SqrMin(Iv x) {
  if (x.lo > 0) return x.lo * x.lo;
  if (x.hi < 0) return x.hi * x.hi;
  return 0.0;
}
// Rounded down: a lower bound of a square may be used to make an upper
// bound sqrt(1 - ...) smaller only if it is itself rounded down.
inline double SqrMinDown(Iv x) { return Down(SqrMin(x)); }

// The range of w . p over the box [lo, hi], rounded outward.
inline Iv Project(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& w) {
  Iv s{0.0, 0.0};
  for (int k = 0; k < 3; ++k) {
    const double x = w[k] * lo[k], y = w[k] * hi[k];
    s = Add(s, Iv{Down(std::min(x, y)), Up(std::max(x, y))});
  }
  return s;
}

// What one arm needs over one sub-box.
struct ArmOverBox {
  // Elbow arc angles [lo, hi] (full: the whole circle).
  bool full = false;
  double cos_lo = 1, sin_lo = 0, cos_hi = 1, sin_hi = 0;
  double cos_mid = 1, sin_mid = 0, cos_half = 1;
  double th_lo = 0, th_hi = 0;  // the angles themselves (when !full), for ElbowAngleBounds
  Iv tu{0, 0};  // t_i . u
  Iv s{1, 1};   // sqrt(1 - tu^2)
  // Bound on | |u|^2 - 1 | for the u the exact model computes (see step
  // (7)); infinite near the reachability boundary, where the unit-norm
  // tightening is then not used.
  double frame_slack = 0;
};

// Computes the elbow-angle interval of arm i over [lo, hi] (step (2)); false
// if no TCP of the box is reachable for this arm.
bool ElbowInterval(const DeltaRobot& robot, int i, const Eigen::Vector3d& lo,
                   const Eigen::Vector3d& hi, ArmOverBox* out) {
  const DeltaGeometry& g = robot.config().geometry;
  const Eigen::Vector3d& e = robot.e(i);
  const Eigen::Vector3d& t = robot.t(i);
  const Iv offset{g.plate_radius - g.base_radius, g.plate_radius - g.base_radius};
  // plate_radius - base_radius is one rounded subtraction: widen it.
  const Iv c_off{Down(offset.lo), Up(offset.hi)};
  Iv a = Add(Project(lo, hi, e), c_off);
  const Iv b{lo.z(), hi.z()};  // d.z = p.z exactly (e_i.z = 0)
  const Iv c = Project(lo, hi, t);
  const Iv ab2 = Add(Sqr(a), Sqr(b));
  const Iv d2 = Add(ab2, Sqr(c));
  const Iv l1{g.upper_arm, g.upper_arm}, l2{g.lower_arm, g.lower_arm};
  const Iv kappa = Sub(Sqr(l1), Sqr(l2));
  const Iv K = Div(Add(d2, kappa), Iv{2.0 * g.upper_arm, 2.0 * g.upper_arm});  // 2x is exact
  const Iv rho = Sqrt(ab2);
  Iv ratio{-kInf, kInf};
  if (rho.lo > 0) {
    ratio = Div(K, rho);
    // Step (7): contain the ratio the exact model computes in floating
    // point, not only the real one.
    const double widen = 1e-14 * (1.0 + d2.hi / (g.upper_arm * rho.lo));
    ratio = Iv{ratio.lo - widen, ratio.hi + widen};
  }
  if (ratio.lo > 1.0 || ratio.hi < -1.0) return false;  // no reachable p in the box
  ratio = Clip(ratio, -1.0, 1.0);
  {
    // Step (7): the exact model's angle errs by at most acos' times its
    // ratio error (<= 1e-14) plus a few ulp; its elbow by l1 times that;
    // |P - E| = L and so |u| = 1 by (l1 / L) times that again, doubled for
    // |u|^2. Infinite when the ratio interval reaches +-1.
    const double m = std::max(std::abs(ratio.lo), std::abs(ratio.hi));
    const double one_minus = 1.0 - m * m;
    const double slope = one_minus > 1e-20 ? 1.0 / std::sqrt(one_minus) : kInf;
    out->frame_slack = 4.0 * (g.upper_arm / g.lower_arm) * (1e-14 * slope + 1e-14) + 1e-14;
  }
  // The computed a = d.e_i also carries rounding (~1e-16 of |p|): widen
  // the rectangle by 1e-14 (ample for TCP coordinates up to ~20 m).
  a = Iv{a.lo - 1e-14, a.hi + 1e-14};
  const double acos_lo = std::acos(ratio.hi);
  const double acos_hi = std::acos(ratio.lo);

  // t . u = (t . p) / L exactly (t is orthogonal to e_i, z and A_i).
  out->tu = Div(c, Iv{g.lower_arm, g.lower_arm});
  out->tu = Clip(out->tu, -1.0, 1.0);
  out->s = Sqrt(Sub(Iv{1.0, 1.0}, Sqr(out->tu)));

  const bool origin_inside = a.lo <= 0 && 0 <= a.hi && b.lo <= 0 && 0 <= b.hi;
  if (origin_inside) {
    out->full = true;
    return true;
  }
  const double ac = 0.5 * (a.lo + a.hi), bc = 0.5 * (b.lo + b.hi);
  const double psi_c = std::atan2(bc, ac);
  double dmin = kInf, dmax = -kInf;
  const double ca[2] = {a.lo, a.hi}, cb[2] = {b.lo, b.hi};
  for (double ak : ca) {
    for (double bk : cb) {
      const double delta = std::atan2(ac * bk - bc * ak, ac * ak + bc * bk);
      dmin = std::min(dmin, delta);
      dmax = std::max(dmax, delta);
    }
  }
  const double th_lo = -(psi_c + dmax) - acos_hi - kAngleMargin;
  const double th_hi = -(psi_c + dmin) - acos_lo + kAngleMargin;
  const double half_width = 0.5 * (th_hi - th_lo);
  if (!(half_width < kPi)) {
    out->full = true;
    return true;
  }
  const double mid = 0.5 * (th_lo + th_hi);
  out->full = false;
  out->th_lo = th_lo;
  out->th_hi = th_hi;
  out->cos_lo = std::cos(th_lo);
  out->sin_lo = std::sin(th_lo);
  out->cos_hi = std::cos(th_hi);
  out->sin_hi = std::sin(th_hi);
  out->cos_mid = std::cos(mid);
  out->sin_mid = std::sin(mid);
  out->cos_half = std::cos(half_width);
  return true;
}

// What the supports of arm i in one direction w need that does not depend
// on the sub-box: computed once per cell and direction instead of once per
// sub-box (the same operations on the same operands, so the same bits).
struct ArmDirection {
  Eigen::Vector3d w;
  double alpha = 0, beta = 0;  // w . e_i, w . z
  double R = 0;                // |(alpha, beta)|
  double base = 0;             // w . A_i (A_i = base_radius e_i)
  double plate = 0;            // plate_radius (w . e_i)
};

ArmDirection MakeArmDirection(const DeltaRobot& robot, int i, const Eigen::Vector3d& w) {
  ArmDirection out;
  out.w = w;
  out.alpha = w.dot(robot.e(i));
  out.beta = w.z();
  // sqrt rather than hypot (no overflow at these magnitudes, and several
  // times faster); its rounding is far inside kCellPad.
  out.R = std::sqrt(out.alpha * out.alpha + out.beta * out.beta);
  out.base = w.dot(robot.actuator_point_B(i));
  out.plate = robot.config().geometry.plate_radius * w.dot(robot.e(i));
  return out;
}

// Support of the elbow arc of arm i in direction w (step (3)).
inline double ArcSupport(double l1, const ArmOverBox& arm, const ArmDirection& w) {
  const double alpha = w.alpha, beta = w.beta, R = w.R;
  const double base = w.base;
  if (arm.full) return base + l1 * R;
  // f(mid) >= R cos(half width) <=> the maximiser lies in the interval;
  // the 1e-12 R tolerance only admits more (R is the largest value anyway).
  const double f_mid = alpha * arm.cos_mid - beta * arm.sin_mid;
  if (f_mid >= R * arm.cos_half - 1e-12 * R) return base + l1 * R;
  const double f_lo = alpha * arm.cos_lo - beta * arm.sin_lo;
  const double f_hi = alpha * arm.cos_hi - beta * arm.sin_hi;
  return base + l1 * std::max(f_lo, f_hi);
}

// Support of the plate-joint box Q + plate_radius e_i in direction w.
inline double PlateSupport(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                           const ArmDirection& d) {
  const Eigen::Vector3d& w = d.w;
  double s = d.plate;
  for (int k = 0; k < 3; ++k) s += std::max(w[k] * lo[k], w[k] * hi[k]);
  return s;
}

// Interval of w . u over the sub-box (step (4)), from the four supports
// h_Pbox(+-w), h_arc(+-w).
inline Iv DotU(double plate_plus, double plate_minus, double arc_plus, double arc_minus,
               double inv_L, double norm) {
  const double up = (plate_plus + arc_minus) * inv_L;
  const double dn = (-plate_minus - arc_plus) * inv_L;
  // These supports are not rounded outward; their O(1e-16) error (and that
  // of inv_L) is absorbed by the 1e-12 margin here, which only widens.
  return Clip(Iv{dn - 1e-12, up + 1e-12}, -norm - 1e-12, norm + 1e-12);
}

// The four directions step (4) needs for one swept-box axis d of arm i:
// +-d and +-(t_i x d), with d . t_i and |t_i x d|.
struct AxisDirections {
  ArmDirection plus, minus, txd_plus, txd_minus;
  double dt = 0;        // d . t_i
  double txd_norm = 0;  // |t_i x d|
};

AxisDirections MakeAxisDirections(const DeltaRobot& robot, int i, const Eigen::Vector3d& d) {
  AxisDirections out;
  out.plus = MakeArmDirection(robot, i, d);
  out.minus = MakeArmDirection(robot, i, -d);
  const Eigen::Vector3d& t = robot.t(i);
  out.dt = d.dot(t);
  const Eigen::Vector3d txd = t.cross(d);
  out.txd_plus = MakeArmDirection(robot, i, txd);
  out.txd_minus = MakeArmDirection(robot, i, -txd);
  out.txd_norm = txd.norm();
  return out;
}

// Upper bounds over the sub-box of the lower-arm body's support in the unit
// directions +d and -d (step (4)). The bounds of |d.u|, |d.v|, |d.n| are the
// same for both signs; only the segment term differs.
void LowerArmSupportBounds(const DeltaRobot& robot, const ArmOverBox& arm,
                           const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                           const AxisDirections& dirs, double* plus, double* minus) {
  const DeltaGeometry& g = robot.config().geometry;
  const double half_w = 0.5 * g.lower_arm_width, r = g.rod_radius;
  const double inv_L = 1.0 / g.lower_arm;
  const double l1 = g.upper_arm;
  const Eigen::Vector3d& d = dirs.plus.w;
  const double arc_p = ArcSupport(l1, arm, dirs.plus), arc_m = ArcSupport(l1, arm, dirs.minus);
  const double plate_p = PlateSupport(lo, hi, dirs.plus);
  const double plate_m = PlateSupport(lo, hi, dirs.minus);
  // A unit vector's components along the box's frame: each <= 1, up to the
  // rounding of |d| (1 to ~1e-16) and the frame's own deviation from
  // orthonormal (step (7)); kOne covers both (infinite: no clipping).
  const double kOne = 1.0 + 1e-12 + arm.frame_slack;
  const Iv du = DotU(plate_p, plate_m, arc_p, arc_m, inv_L, kOne);
  Iv dv{-kOne, kOne}, dn{-kOne, kOne};
  if (arm.s.lo > 0) {
    const double dt = dirs.dt;
    const Iv num = Sub(Iv{Down(dt), Up(dt)}, Mul(arm.tu, du));
    dv = Clip(Div(num, arm.s), -kOne, kOne);
    const Iv un = DotU(PlateSupport(lo, hi, dirs.txd_plus), PlateSupport(lo, hi, dirs.txd_minus),
                       ArcSupport(l1, arm, dirs.txd_plus), ArcSupport(l1, arm, dirs.txd_minus),
                       inv_L, dirs.txd_norm * kOne);
    dn = Clip(Div(un, arm.s), -kOne, kOne);
  }
  // (d.u)^2 + (d.v)^2 + (d.n)^2 = |d|^2 <= kOne^2 (up to the frame slack).
  const double one2 = kOne * kOne;
  const double u2 = SqrMinDown(du), v2 = SqrMinDown(dv), n2 = SqrMinDown(dn);
  const double mu = std::min(AbsMax(du), std::sqrt(std::max(0.0, one2 - v2 - n2)));
  const double mv = std::min(AbsMax(dv), std::sqrt(std::max(0.0, one2 - u2 - n2)));
  const double mn = std::min(AbsMax(dn), std::sqrt(std::max(0.0, one2 - u2 - v2)));
  const double rect =
      half_w * std::min(AbsMax(arm.tu) * mu + arm.s.hi * mv, std::sqrt(std::max(0.0, one2 - n2)));
  const double rest = rect + r * (mu + mv + mn);
  *plus = std::max(arc_p, plate_p) + rest;
  *minus = std::max(arc_m, plate_m) + rest;
  // A cap that is always finite: every corner of the box at p lies within
  // |centre - P| + |half|_1 <= L/2 + (L/2 + w + 3r) of P = p + plate e_i,
  // so within plate_radius + L + w + 3r of p (doubled margin for |d| and
  // rounding). Where the bounds above are infinite (a sub-box at the
  // reachability boundary with |tu| reaching 1, step (7)) this keeps the box
  // finite, so no NaN can reach a caller's AABB test.
  const double reach = 2.0 * (g.plate_radius + g.lower_arm + g.lower_arm_width + 3.0 * r);
  double box_plus = 0.0, box_minus = 0.0;
  for (int k = 0; k < 3; ++k) {
    box_plus += std::max(d[k] * lo[k], d[k] * hi[k]);
    box_minus += std::max(-d[k] * lo[k], -d[k] * hi[k]);
  }
  *plus = std::min(*plus, box_plus + reach);
  *minus = std::min(*minus, box_minus + reach);
}

// ---- The support bounds of step (4), eight sub-boxes at a time -----------
//
// LowerArmSupportBounds on 8 sub-boxes (lanes) of one arm and one axis: the
// same IEEE operations on the same operands in the same order, lane by
// lane, so the same bits (IEEE +, -, *, /, sqrt are exact functions of
// their operands at any register width). std::max(a, b) is (a < b) ? b : a
// and std::min(a, b) is (b < a) ? b : a, written as such (a max instruction
// would treat NaN and -0 differently); negation flips the sign bit (0 - x
// differs at x = 0); branches become per-lane selects of both sides. No
// fused multiply-add (one rounding instead of two): GCC contracts even
// intrinsics for AVX-512F under its default -ffp-contract=fast, so the
// region is compiled with fp-contract off. swept_bodies_test compares the
// bodies of whole grids with both paths bit for bit.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define CTAB_SWEPT_AVX512 1

// The sub-boxes of one lane group: per arm the ArmOverBox fields, per lane.
struct SubBoxLanes {
  alignas(64) double lo[3][8], hi[3][8];
  struct Arm {
    alignas(64) double cos_lo[8], sin_lo[8], cos_hi[8], sin_hi[8], cos_mid[8], sin_mid[8],
        cos_half[8], tu_lo[8], tu_hi[8], s_lo[8], s_hi[8], frame_slack[8];
    uint8_t full = 0;  // bit l: lane l's arc is the whole circle
  } arm[3];
  int count = 0;

  void Add(const Eigen::Vector3d& qlo, const Eigen::Vector3d& qhi, const ArmOverBox* arms) {
    const int l = count++;
    for (int k = 0; k < 3; ++k) {
      lo[k][l] = qlo[k];
      hi[k][l] = qhi[k];
    }
    for (int i = 0; i < 3; ++i) {
      Arm& a = arm[i];
      const ArmOverBox& b = arms[i];
      a.cos_lo[l] = b.cos_lo;
      a.sin_lo[l] = b.sin_lo;
      a.cos_hi[l] = b.cos_hi;
      a.sin_hi[l] = b.sin_hi;
      a.cos_mid[l] = b.cos_mid;
      a.sin_mid[l] = b.sin_mid;
      a.cos_half[l] = b.cos_half;
      a.tu_lo[l] = b.tu.lo;
      a.tu_hi[l] = b.tu.hi;
      a.s_lo[l] = b.s.lo;
      a.s_hi[l] = b.s.hi;
      a.frame_slack[l] = b.frame_slack;
      if (b.full) a.full = static_cast<uint8_t>(a.full | (1u << l));
    }
  }
  // Unused lanes repeat lane 0 (finite values; their results are ignored).
  void Pad() {
    for (int l = count; l < 8; ++l) {
      for (int k = 0; k < 3; ++k) {
        lo[k][l] = lo[k][0];
        hi[k][l] = hi[k][0];
      }
      for (Arm& a : arm) {
        for (double* f : {a.cos_lo, a.sin_lo, a.cos_hi, a.sin_hi, a.cos_mid, a.sin_mid, a.cos_half,
                          a.tu_lo, a.tu_hi, a.s_lo, a.s_hi, a.frame_slack}) {
          f[l] = f[0];
        }
      }
    }
  }
};

#pragma GCC push_options
#pragma GCC target("avx512f")
#pragma GCC optimize("fp-contract=off")

namespace avx512 {

using V = __m512d;
inline V Set(double x) { return _mm512_set1_pd(x); }
inline V Load(const double* p) { return _mm512_load_pd(p); }
inline V Add(V a, V b) { return _mm512_add_pd(a, b); }
inline V Sub(V a, V b) { return _mm512_sub_pd(a, b); }
inline V Mul(V a, V b) { return _mm512_mul_pd(a, b); }
inline V Neg(V a) {
  return _mm512_castsi512_pd(
      _mm512_xor_si512(_mm512_castpd_si512(a), _mm512_set1_epi64(INT64_MIN)));
}
inline V Abs(V a) { return _mm512_abs_pd(a); }
// std::max(a, b) = (a < b) ? b : a; std::min(a, b) = (b < a) ? b : a.
inline V Max(V a, V b) { return _mm512_mask_blend_pd(_mm512_cmp_pd_mask(a, b, _CMP_LT_OQ), a, b); }
inline V Min(V a, V b) { return _mm512_mask_blend_pd(_mm512_cmp_pd_mask(b, a, _CMP_LT_OQ), a, b); }
inline V Down(V y) { return Sub(y, Add(Mul(Abs(y), Set(4.5e-16)), Set(1e-300))); }
inline V Up(V y) { return Add(y, Add(Mul(Abs(y), Set(4.5e-16)), Set(1e-300))); }
struct IvV {
  V lo, hi;
};

// ArcSupport per lane.
inline V Arc(double l1, const SubBoxLanes::Arm& arm, const ArmDirection& w) {
  const V top = Set(w.base + l1 * w.R);
  const V alpha = Set(w.alpha), beta = Set(w.beta);
  const V f_mid = Sub(Mul(alpha, Load(arm.cos_mid)), Mul(beta, Load(arm.sin_mid)));
  const V thr = Sub(Mul(Set(w.R), Load(arm.cos_half)), Set(1e-12 * w.R));
  const __mmask8 take_top =
      static_cast<__mmask8>(arm.full | _mm512_cmp_pd_mask(f_mid, thr, _CMP_GE_OQ));
  const V f_lo = Sub(Mul(alpha, Load(arm.cos_lo)), Mul(beta, Load(arm.sin_lo)));
  const V f_hi = Sub(Mul(alpha, Load(arm.cos_hi)), Mul(beta, Load(arm.sin_hi)));
  const V other = Add(Set(w.base), Mul(Set(l1), Max(f_lo, f_hi)));
  return _mm512_mask_blend_pd(take_top, other, top);
}

// PlateSupport per lane.
inline V Plate(const SubBoxLanes& q, const ArmDirection& d) {
  V s = Set(d.plate);
  for (int k = 0; k < 3; ++k) {
    const V w = Set(d.w[k]);
    s = Add(s, Max(Mul(w, Load(q.lo[k])), Mul(w, Load(q.hi[k]))));
  }
  return s;
}

inline IvV DotU(V plate_plus, V plate_minus, V arc_plus, V arc_minus, double inv_L, V norm) {
  const V up = Mul(Add(plate_plus, arc_minus), Set(inv_L));
  const V dn = Mul(Sub(Neg(plate_minus), arc_plus), Set(inv_L));
  return {Max(Sub(dn, Set(1e-12)), Sub(Neg(norm), Set(1e-12))),
          Min(Add(up, Set(1e-12)), Add(norm, Set(1e-12)))};
}

inline IvV MulIv(IvV x, IvV y) {
  const V p1 = Mul(x.lo, y.lo), p2 = Mul(x.lo, y.hi), p3 = Mul(x.hi, y.lo), p4 = Mul(x.hi, y.hi);
  return {Down(Min(Min(p1, p2), Min(p3, p4))), Up(Max(Max(p1, p2), Max(p3, p4)))};
}
inline IvV DivIv(IvV x, IvV y) {
  const V q1 = _mm512_div_pd(x.lo, y.lo), q2 = _mm512_div_pd(x.lo, y.hi);
  const V q3 = _mm512_div_pd(x.hi, y.lo), q4 = _mm512_div_pd(x.hi, y.hi);
  return {Down(Min(Min(q1, q2), Min(q3, q4))), Up(Max(Max(q1, q2), Max(q3, q4)))};
}
inline IvV Clip(IvV x, V lo, V hi) { return {Max(x.lo, lo), Min(x.hi, hi)}; }
inline V AbsMax(IvV x) { return Max(Abs(x.lo), Abs(x.hi)); }
// SqrMinDown: Down(lo > 0 ? lo^2 : hi < 0 ? hi^2 : 0).
inline V SqrMinDown(IvV x) {
  const V zero = _mm512_setzero_pd();
  V m = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(x.hi, zero, _CMP_LT_OQ), zero, Mul(x.hi, x.hi));
  m = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(x.lo, zero, _CMP_GT_OQ), m, Mul(x.lo, x.lo));
  return Down(m);
}
// std::sqrt(std::max(0.0, x)).
inline V SqrtMax0(V x) {
  const V zero = _mm512_setzero_pd();
  // maskz with every lane: the plain sqrt intrinsic trips a false
  // -Wuninitialized in GCC 12 (its _mm512_undefined_pd).
  return _mm512_maskz_sqrt_pd(
      static_cast<__mmask8>(0xff),
      _mm512_mask_blend_pd(_mm512_cmp_pd_mask(zero, x, _CMP_LT_OQ), zero, x));
}

// LowerArmSupportBounds for the lanes of `q`, arm i.
void SupportBounds(const DeltaRobot& robot, const SubBoxLanes& q, int i, const AxisDirections& dirs,
                   double* plus, double* minus) {
  const DeltaGeometry& g = robot.config().geometry;
  const SubBoxLanes::Arm& arm = q.arm[i];
  const double half_w = 0.5 * g.lower_arm_width, r = g.rod_radius;
  const double inv_L = 1.0 / g.lower_arm;
  const double l1 = g.upper_arm;
  const Eigen::Vector3d& d = dirs.plus.w;
  const V arc_p = Arc(l1, arm, dirs.plus), arc_m = Arc(l1, arm, dirs.minus);
  const V plate_p = Plate(q, dirs.plus), plate_m = Plate(q, dirs.minus);
  const V kOne = Add(Set(1.0 + 1e-12), Load(arm.frame_slack));
  const IvV du = DotU(plate_p, plate_m, arc_p, arc_m, inv_L, kOne);
  IvV dv{Neg(kOne), kOne}, dn{Neg(kOne), kOne};
  {
    const IvV tu{Load(arm.tu_lo), Load(arm.tu_hi)};
    const IvV sv{Load(arm.s_lo), Load(arm.s_hi)};
    const __mmask8 s_pos = _mm512_cmp_pd_mask(sv.lo, _mm512_setzero_pd(), _CMP_GT_OQ);
    if (s_pos != 0) {
      const double dt = dirs.dt;
      const IvV mul = MulIv(tu, du);
      const IvV num{Down(Sub(Set(ctab::Down(dt)), mul.hi)), Up(Sub(Set(ctab::Up(dt)), mul.lo))};
      const IvV dv2 = Clip(DivIv(num, sv), Neg(kOne), kOne);
      const IvV un =
          DotU(Plate(q, dirs.txd_plus), Plate(q, dirs.txd_minus), Arc(l1, arm, dirs.txd_plus),
               Arc(l1, arm, dirs.txd_minus), inv_L, Mul(Set(dirs.txd_norm), kOne));
      const IvV dn2 = Clip(DivIv(un, sv), Neg(kOne), kOne);
      dv = {_mm512_mask_blend_pd(s_pos, dv.lo, dv2.lo), _mm512_mask_blend_pd(s_pos, dv.hi, dv2.hi)};
      dn = {_mm512_mask_blend_pd(s_pos, dn.lo, dn2.lo), _mm512_mask_blend_pd(s_pos, dn.hi, dn2.hi)};
    }
    const V one2 = Mul(kOne, kOne);
    const V u2 = SqrMinDown(du), v2 = SqrMinDown(dv), n2 = SqrMinDown(dn);
    const V mu = Min(AbsMax(du), SqrtMax0(Sub(Sub(one2, v2), n2)));
    const V mv = Min(AbsMax(dv), SqrtMax0(Sub(Sub(one2, u2), n2)));
    const V mn = Min(AbsMax(dn), SqrtMax0(Sub(Sub(one2, u2), v2)));
    const V rect =
        Mul(Set(half_w), Min(Add(Mul(AbsMax(tu), mu), Mul(sv.hi, mv)), SqrtMax0(Sub(one2, n2))));
    const V rest = Add(rect, Mul(Set(r), Add(Add(mu, mv), mn)));
    V p = Add(Max(arc_p, plate_p), rest);
    V m = Add(Max(arc_m, plate_m), rest);
    const double reach = 2.0 * (g.plate_radius + g.lower_arm + g.lower_arm_width + 3.0 * r);
    V box_plus = _mm512_setzero_pd(), box_minus = _mm512_setzero_pd();
    for (int k = 0; k < 3; ++k) {
      const V lo = Load(q.lo[k]), hi = Load(q.hi[k]);
      box_plus = Add(box_plus, Max(Mul(Set(d[k]), lo), Mul(Set(d[k]), hi)));
      box_minus = Add(box_minus, Max(Mul(Set(-d[k]), lo), Mul(Set(-d[k]), hi)));
    }
    p = Min(p, Add(box_plus, Set(reach)));
    m = Min(m, Add(box_minus, Set(reach)));
    _mm512_storeu_pd(plus, p);
    _mm512_storeu_pd(minus, m);
  }
}

}  // namespace avx512

#pragma GCC pop_options
#endif  // __x86_64__ && GCC

// Orthonormal, right-handed axes of the exact lower-arm boxes at a
// reachable TCP of [lo, hi] (the centre, else a sub-box centre), else B's.
// Any axes give a valid swept box (step (5)); these make it tight.
void ReferenceAxes(const DeltaRobot& robot, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                   int k, Eigen::Matrix3d axes[3]) {
  BodySet bodies;
  bool ok = robot.Bodies_B(0.5 * (lo + hi), &bodies);
  for (int s = 0; !ok && s < k * k * k; ++s) {
    const Eigen::Vector3d f((s % k + 0.5) / k, ((s / k) % k + 0.5) / k, (s / (k * k) + 0.5) / k);
    ok = robot.Bodies_B(lo + (hi - lo).cwiseProduct(f), &bodies);
  }
  for (int i = 0; i < 3; ++i) {
    if (!ok) {
      axes[i].setIdentity();
      continue;
    }
    const Eigen::Matrix3d& ax = bodies.body[i].axes;
    const Eigen::Vector3d u = ax.col(0).normalized();
    const Eigen::Vector3d v = (ax.col(1) - u.dot(ax.col(1)) * u).normalized();
    axes[i].col(0) = u;
    axes[i].col(1) = v;
    axes[i].col(2) = u.cross(v);
  }
}

}  // namespace

TcpBox GridCellBox(const RobotConfig& robot, const std::array<uint32_t, 3>& grid,
                   const std::array<uint32_t, 3>& cell) {
  TcpBox box;
  for (int k = 0; k < 3; ++k) {
    const AxisGrid axis(robot.workspace.min[k], robot.workspace.max[k], grid[k]);
    box.lo[k] = axis.lower(cell[k]) - kCellPad;
    box.hi[k] = axis.upper(cell[k]) + kCellPad;
  }
  return box;
}

namespace {

std::atomic<int> g_swept_kernel{static_cast<int>(SweptKernel::kAuto)};

#ifdef CTAB_SWEPT_AVX512
bool UseSweptSimd() {
  static const bool cpu = __builtin_cpu_supports("avx512f");
  return cpu &&
         g_swept_kernel.load(std::memory_order_relaxed) == static_cast<int>(SweptKernel::kAuto);
}
#endif

// Steps (1)-(5) for given per-arm axes: fills out->body[0..2] with the box
// of slabs along axes[i] that holds arm i over the cell, then the tool boxes
// (step (6)); in W if `to_world`, else in B (the same boxes before ToWorld).
void SweptWithAxes(const DeltaRobot& robot, const TcpBox& cell, int k,
                   const Eigen::Matrix3d axes[3], bool to_world, BodySet* out) {
  const Eigen::Vector3d& lo = cell.lo;
  const Eigen::Vector3d& hi = cell.hi;
  // h[i][2 * j + s]: support bound of arm i in direction (s ? -1 : +1) axis j.
  double h[3][6];
  bool any[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    for (double& x : h[i]) x = -kInf;
  }
  // The directions depend on the cell's axes only, not on the sub-box.
  AxisDirections dirs[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) dirs[i][j] = MakeAxisDirections(robot, i, axes[i].col(j));
  }

  // Sub-box edges: index 0 is lo, index k is hi (exactly), shared between
  // neighbours, so the sub-boxes cover the cell.
  auto edge = [&](int axis, int j) {
    if (j == 0) return lo[axis];
    if (j == k) return hi[axis];
    return lo[axis] + (hi[axis] - lo[axis]) * (static_cast<double>(j) / k);
  };
#ifdef CTAB_SWEPT_AVX512
  // Reachable sub-boxes are gathered eight at a time and their bounds
  // folded into h in sub-box order, as the scalar loop below does.
  const bool simd = UseSweptSimd();
  SubBoxLanes group;
  auto flush = [&]() {
    if (group.count == 0) return;
    group.Pad();
    for (int i = 0; i < 3; ++i) {
      any[i] = true;
      for (int j = 0; j < 3; ++j) {
        alignas(64) double plus[8], minus[8];
        avx512::SupportBounds(robot, group, i, dirs[i][j], plus, minus);
        for (int l = 0; l < group.count; ++l) {
          h[i][2 * j] = std::max(h[i][2 * j], plus[l]);
          h[i][2 * j + 1] = std::max(h[i][2 * j + 1], minus[l]);
        }
      }
    }
    group = SubBoxLanes();
  };
#endif
  for (int sx = 0; sx < k; ++sx) {
    for (int sy = 0; sy < k; ++sy) {
      for (int sz = 0; sz < k; ++sz) {
        const Eigen::Vector3d qlo(edge(0, sx), edge(1, sy), edge(2, sz));
        const Eigen::Vector3d qhi(edge(0, sx + 1), edge(1, sy + 1), edge(2, sz + 1));
        ArmOverBox arm[3];
        bool reachable = true;
        for (int i = 0; i < 3 && reachable; ++i) {
          reachable = ElbowInterval(robot, i, qlo, qhi, &arm[i]);
        }
        // A TCP is reachable only if all three arms are: if one arm has no
        // reachable TCP in Q, Q contributes no body.
        if (!reachable) continue;
#ifdef CTAB_SWEPT_AVX512
        if (simd) {
          group.Add(qlo, qhi, arm);
          if (group.count == 8) flush();
          continue;
        }
#endif
        for (int i = 0; i < 3; ++i) {
          any[i] = true;
          for (int j = 0; j < 3; ++j) {
            double plus, minus;
            LowerArmSupportBounds(robot, arm[i], qlo, qhi, dirs[i][j], &plus, &minus);
            h[i][2 * j] = std::max(h[i][2 * j], plus);
            h[i][2 * j + 1] = std::max(h[i][2 * j + 1], minus);
          }
        }
      }
    }
  }
#ifdef CTAB_SWEPT_AVX512
  if (simd) flush();
#endif

  for (int i = 0; i < 3; ++i) {
    Obb box_B;
    box_B.axes = axes[i];
    if (!any[i]) {
      // No reachable TCP in the cell: no body to contain. A point box at the
      // cell centre keeps the set well formed.
      box_B.center = 0.5 * (lo + hi);
      box_B.half.setZero();
    } else {
      box_B.center.setZero();
      for (int j = 0; j < 3; ++j) {
        const double plus = h[i][2 * j], minus = h[i][2 * j + 1];
        box_B.center += 0.5 * (plus - minus) * axes[i].col(j);
        box_B.half[j] = 0.5 * (plus + minus) + kCellPad;
      }
    }
    out->body[i] = to_world ? robot.ToWorld(box_B) : box_B;
  }
  int b = 3;
  const Eigen::Vector3d mid = 0.5 * (lo + hi), grow = 0.5 * (hi - lo);
  for (const ToolBox& tool : robot.config().tools) {
    if (b >= kMaxBodies) break;
    Obb box_B;
    box_B.center = mid + Eigen::Vector3d(tool.center[0], tool.center[1], tool.center[2]);
    box_B.half = Eigen::Vector3d(tool.half_extents[0], tool.half_extents[1], tool.half_extents[2]) +
                 grow + Eigen::Vector3d::Constant(kCellPad);
    out->body[b++] = to_world ? robot.ToWorld(box_B) : box_B;
  }
  out->count = b;
}

}  // namespace

void SetSweptKernelForTesting(SweptKernel kernel) {
  g_swept_kernel.store(static_cast<int>(kernel), std::memory_order_relaxed);
}

void SweptBodies(const DeltaRobot& robot, const TcpBox& cell, const SweptOptions& options,
                 BodySet* out) {
  const int k = std::max(1, options.subdivisions);
  Eigen::Matrix3d axes[3];
  ReferenceAxes(robot, cell.lo, cell.hi, k, axes);
  SweptWithAxes(robot, cell, k, axes, /*to_world=*/true, out);
}

ElbowBounds ElbowAngleBounds(const DeltaRobot& robot, int i, const TcpBox& box) {
  ArmOverBox arm;
  ElbowBounds out;
  out.reachable = ElbowInterval(robot, i, box.lo, box.hi, &arm);
  out.full = arm.full;
  out.frame_slack = arm.frame_slack;
  out.lo = arm.th_lo;
  out.hi = arm.th_hi;
  return out;
}

void SweptBodies_B(const DeltaRobot& robot, const TcpBox& cell, const SweptOptions& options,
                   BodySet* out_B) {
  const int k = std::max(1, options.subdivisions);
  Eigen::Matrix3d axes[3];
  ReferenceAxes(robot, cell.lo, cell.hi, k, axes);
  SweptWithAxes(robot, cell, k, axes, /*to_world=*/false, out_B);
}

void SweptBounds(const DeltaRobot& robot, const TcpBox& cell, const SweptOptions& options,
                 std::array<Aabb, kMaxBodies>* out, int* count) {
  const int k = std::max(1, options.subdivisions);
  // W's axes expressed in B: the slabs of step (5) along them are the
  // world AABB of the arm over the cell, without the corners an AABB of a
  // tilted swept box would add.
  const Eigen::Matrix3d world_in_B = robot.X_WB().linear().transpose();
  const Eigen::Matrix3d axes[3] = {world_in_B, world_in_B, world_in_B};
  BodySet boxes;
  SweptWithAxes(robot, cell, k, axes, /*to_world=*/true, &boxes);
  // The boxes in W have axes R_WB R_WB^T = I up to rounding; BoundsOf covers
  // that rounding only to ~1e-16, inside the kCellPad the boxes carry.
  for (int b = 0; b < boxes.count; ++b) (*out)[b] = BoundsOf(boxes.body[b]);
  *count = boxes.count;
}

}  // namespace ctab
