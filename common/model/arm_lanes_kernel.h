// The kernel of ArmBoxLanes (arm_lanes.h), generic in its lane type V so
// that arm_lanes.cc runs it on SSE2 lanes (Sse2 below), arm_lanes_avx.cc
// on AVX lanes, and arm_lanes_test also on deliberately altered lanes (the
// test must see those differ).
//
// V provides: type T (kWidth doubles), Gather (lane j from *p[j]),
// Scatter (lane j to *p[j]), Splat, Add, Sub, Mul, Div, Sqrt, Abs,
// Max(x, y) with std::max(y, x)'s result ((y < x) ? x : y; the only use
// is Max(x, 0)), LeMask / GtMask (bit j: lane j compares true; false on
// NaN) and Dot3 (Eigen's order: (a0 b0 + a1 b1) + a2 b2).
//
// Every step below is the same operation, on the same operands, as
// DeltaRobot::ElbowTrig and ArmBox (delta_robot.cc) perform for one arm;
// the comments name the scalar expression each step reproduces.
#ifndef CTAB_COMMON_MODEL_ARM_LANES_KERNEL_H_
#define CTAB_COMMON_MODEL_ARM_LANES_KERNEL_H_

#include <emmintrin.h>

#include <cstddef>
#include <cstdint>

#include "common/model/arm_lanes.h"
#include "common/model/lane_ops_sse2.h"

// Internal linkage: arm_lanes_avx.cc compiles this header for AVX, so no
// function of it may be shared with the baseline translation units.
namespace ctab::arm_lanes {
namespace {

// Two lanes of SSE2, the x86-64 baseline: each operation is the scalar
// one (addsd, mulsd, divsd, sqrtsd ...) on each lane.
struct Sse2 : lane_ops::Sse2Ops {
  static T Gather(const double* const* p) { return _mm_set_pd(*p[1], *p[0]); }
  static void Scatter(T x, double* const* p) {
    _mm_storel_pd(p[0], x);
    _mm_storeh_pd(p[1], x);
  }
  static T Dot3(const T* a, const T* b) {
    return Add(Add(Mul(a[0], b[0]), Mul(a[1], b[1])), Mul(a[2], b[2]));
  }
};

template <class V>
uint64_t Run(const ArmLaneJob* jobs, int n) noexcept {
  using T = typename V::T;
  constexpr int W = V::kWidth;
  uint64_t out = 0;
  // Where lanes that must not write (unreachable, rare branch, padding) go.
  double sink[W][15];
  for (int g = 0; g < n; g += W) {
    const ArmLaneJob* lane[W];
    for (int j = 0; j < W; ++j) lane[j] = &jobs[g + j < n ? g + j : n - 1];
    const double* p[W];
    auto constant = [&](size_t offset) {
      for (int j = 0; j < W; ++j) {
        p[j] = reinterpret_cast<const double*>(reinterpret_cast<const char*>(lane[j]->arm) +
                                               offset);
      }
      return V::Gather(p);
    };
    auto vec = [&](size_t offset, T* x) {
      for (int k = 0; k < 3; ++k) x[k] = constant(offset + k * sizeof(double));
    };
    auto tcp = [&](bool world, T* x) {
      for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < W; ++j) p[j] = (world ? lane[j]->p_W : lane[j]->p_B) + k;
        x[k] = V::Gather(p);
      }
    };
    const T zero = V::Splat(0.0);

    // ElbowTrig.
    T p_B[3], e_B[3];
    tcp(false, p_B);
    vec(offsetof(ArmConstants, e_B), e_B);
    const T pmb = constant(offsetof(ArmConstants, plate_minus_base));
    T d[3];  // d = p_B + (plate_radius - base_radius) * e_[i]
    for (int k = 0; k < 3; ++k) d[k] = V::Add(p_B[k], V::Mul(pmb, e_B[k]));
    const T a = V::Dot3(d, e_B);  // d.dot(e_[i])
    const T b = d[2];
    const T rho = V::Sqrt(V::Add(V::Mul(a, a), V::Mul(b, b)));  // sqrt(a * a + b * b)
    // (d.squaredNorm() + upper^2 - lower^2) / (2.0 * upper)
    const T K = V::Div(V::Sub(V::Add(V::Dot3(d, d), constant(offsetof(ArmConstants, upper_sq))),
                              constant(offsetof(ArmConstants, lower_sq))),
                       constant(offsetof(ArmConstants, two_upper)));
    const unsigned reach = V::LeMask(V::Abs(K), rho);  // !(|K| <= rho): unreachable
    unsigned rare = ~V::GtMask(rho, zero);             // rho > 0.0 else ArmBody's branch
    const T c_psi = V::Div(a, rho), s_psi = V::Div(b, rho), c_alpha = V::Div(K, rho);
    // sqrt(std::max(0.0, 1.0 - c_alpha * c_alpha))
    const T s_alpha = V::Sqrt(V::Max(V::Sub(V::Splat(1.0), V::Mul(c_alpha, c_alpha)), zero));
    const T cos_th = V::Sub(V::Mul(c_psi, c_alpha), V::Mul(s_psi, s_alpha));
    const T minus_sin_th = V::Add(V::Mul(s_psi, c_alpha), V::Mul(c_psi, s_alpha));

    // ArmBody: E = actuator_W_[i] + upper * (cos_th * e_W_[i] + minus_sin_th * z),
    // P = p_W + plate_radius * e_W_[i].
    T e_W[3], act[3], p_W[3];
    vec(offsetof(ArmConstants, e_W), e_W);
    vec(offsetof(ArmConstants, actuator_W), act);
    tcp(true, p_W);
    const T upper = constant(offsetof(ArmConstants, upper));
    const T plate = constant(offsetof(ArmConstants, plate));
    const T z[3] = {zero, zero, V::Splat(1.0)};
    T E[3], P[3];
    for (int k = 0; k < 3; ++k) {
      E[k] = V::Add(act[k],
                    V::Mul(upper, V::Add(V::Mul(cos_th, e_W[k]), V::Mul(minus_sin_th, z[k]))));
      P[k] = V::Add(p_W[k], V::Mul(plate, e_W[k]));
    }

    // ArmBox.
    const T L = constant(offsetof(ArmConstants, lower));
    T u[3], t[3], v[3];
    vec(offsetof(ArmConstants, t_W), t);
    for (int k = 0; k < 3; ++k) u[k] = V::Div(V::Sub(P[k], E[k]), L);  // (P - E) / L
    const T tu = V::Dot3(t, u);                                        // t.dot(u)
    for (int k = 0; k < 3; ++k) v[k] = V::Sub(t[k], V::Mul(tu, u[k]));  // t - tu * u
    const T v_norm = V::Sqrt(V::Dot3(v, v));                            // v.norm()
    rare |= ~V::GtMask(v_norm, V::Splat(1e-12));  // else unitOrthogonal
    for (int k = 0; k < 3; ++k) v[k] = V::Div(v[k], v_norm);  // v /= v_norm
    T center[3], w[3];
    for (int k = 0; k < 3; ++k) center[k] = V::Mul(V::Splat(0.5), V::Add(E[k], P[k]));
    // u.cross(v), Eigen's order.
    w[0] = V::Sub(V::Mul(u[1], v[2]), V::Mul(u[2], v[1]));
    w[1] = V::Sub(V::Mul(u[2], v[0]), V::Mul(u[0], v[2]));
    w[2] = V::Sub(V::Mul(u[0], v[1]), V::Mul(u[1], v[0]));
    // s = sqrt(max(0, 1 - tu * tu)); half = (0.5 L + 0.5 w |tu| + r, 0.5 w s + r, r).
    const T s = V::Sqrt(V::Max(V::Sub(V::Splat(1.0), V::Mul(tu, tu)), zero));
    const T half_width = constant(offsetof(ArmConstants, half_width));
    const T rod = constant(offsetof(ArmConstants, rod));
    T half[3];
    half[0] = V::Add(V::Add(constant(offsetof(ArmConstants, half_lower)),
                            V::Mul(half_width, V::Abs(tu))),
                     rod);
    half[1] = V::Add(V::Mul(half_width, s), rod);
    half[2] = rod;

    // Results and stores: every lane of a real job writes its box (which
    // the caller discards or overwrites if the arm does not reach or met a
    // rare branch), so that no store waits for the masks; padding lanes
    // write to the sink.
    double *c_out[W], *a_out[W], *h_out[W];
    for (int j = 0; j < W; ++j) {
      const bool real = g + j < n;
      c_out[j] = real ? lane[j]->center : sink[j];
      a_out[j] = real ? lane[j]->axes : sink[j] + 3;
      h_out[j] = real ? lane[j]->half : sink[j] + 12;
    }
    double* q[W];
    auto store = [&](const T& x, double* const* base, int index) {
      for (int j = 0; j < W; ++j) q[j] = base[j] + index;
      V::Scatter(x, q);
    };
    for (int k = 0; k < 3; ++k) {
      store(center[k], c_out, k);
      store(u[k], a_out, k);
      store(v[k], a_out, 3 + k);
      store(w[k], a_out, 6 + k);
      store(half[k], h_out, k);
    }
    for (int j = 0; j < W && g + j < n; ++j) {
      out |= uint64_t{(reach >> j) & 1u} << (2 * (g + j));
      out |= uint64_t{(reach >> j) & (rare >> j) & 1u} << (2 * (g + j) + 1);
    }
  }
  return out;
}

}  // namespace
}  // namespace ctab::arm_lanes

#endif  // CTAB_COMMON_MODEL_ARM_LANES_KERNEL_H_
