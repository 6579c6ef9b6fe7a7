#include "common/model/delta_robot.h"

#include <cmath>
#include <numbers>

namespace ctab {

DeltaRobot::DeltaRobot(const RobotConfig& config) : config_(config) {
  for (int i = 0; i < 3; ++i) {
    const double phi = i * (2.0 * std::numbers::pi / 3.0);  // 120 degrees apart
    e_[i] = Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0);
    t_[i] = Eigen::Vector3d(-std::sin(phi), std::cos(phi), 0.0);
  }
  X_WB_ = Eigen::Isometry3d::Identity();
  X_WB_.translation() = Eigen::Vector3d(config_.mount.position[0], config_.mount.position[1],
                                        config_.mount.position[2]);
  X_WB_.linear() =
      Eigen::AngleAxisd(config_.mount.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int i = 0; i < 3; ++i) {
    e_W_[i] = X_WB_.linear() * e_[i];
    t_W_[i] = X_WB_.linear() * t_[i];
    actuator_W_[i] = X_WB_ * actuator_point_B(i);
  }
  for (size_t k = 0; k < config_.tools.size() && k < tool_center_W_.size(); ++k) {
    const ToolBox& tool = config_.tools[k];
    tool_center_W_[k] =
        X_WB_.linear() * Eigen::Vector3d(tool.center[0], tool.center[1], tool.center[2]);
  }
  const DeltaGeometry& g = config_.geometry;
  for (int i = 0; i < 3; ++i) {
    ArmConstants& c = arm_[i];
    for (int k = 0; k < 3; ++k) {
      c.e_B[k] = e_[i][k];
      c.e_W[k] = e_W_[i][k];
      c.t_W[k] = t_W_[i][k];
      c.actuator_W[k] = actuator_W_[i][k];
    }
    // The same expressions as ElbowTrig and ArmBox: the same bits.
    c.plate_minus_base = g.plate_radius - g.base_radius;
    c.upper = g.upper_arm;
    c.upper_sq = g.upper_arm * g.upper_arm;
    c.lower_sq = g.lower_arm * g.lower_arm;
    c.two_upper = 2.0 * g.upper_arm;
    c.plate = g.plate_radius;
    c.lower = g.lower_arm;
    c.half_lower = 0.5 * g.lower_arm;
    c.half_width = 0.5 * g.lower_arm_width;
    c.rod = g.rod_radius;
  }
}

bool DeltaRobot::InverseKinematics(const Eigen::Vector3d& p_B, Eigen::Vector3d* theta) const {
  const DeltaGeometry& g = config_.geometry;
  for (int i = 0; i < 3; ++i) {
    // d = P_i - A_i = p + (plate_radius - base_radius) e_i.
    const Eigen::Vector3d d = p_B + (g.plate_radius - g.base_radius) * e_[i];
    const double a = d.dot(e_[i]);
    const double b = d.z();
    // sqrt rather than hypot: no overflow at these magnitudes, and the
    // same expression as Bodies_B, so both agree on reachability.
    const double rho = std::sqrt(a * a + b * b);
    const double K = (d.squaredNorm() + g.upper_arm * g.upper_arm - g.lower_arm * g.lower_arm) /
                     (2.0 * g.upper_arm);
    // Written as !(<=) so that NaN input is unreachable.
    if (!(std::abs(K) <= rho)) return false;
    // rho == 0 (then K == 0): every elbow angle closes the loop; take
    // acos(0). Otherwise |K| <= rho makes |K / rho| <= 1 exactly (IEEE
    // division is monotone), so acos never sees a value outside [-1, 1].
    const double ratio = rho > 0.0 ? K / rho : 0.0;
    (*theta)[i] = -std::atan2(b, a) - std::acos(ratio);  // elbow-out branch
  }
  return true;
}

Eigen::Vector3d DeltaRobot::Elbow_B(int i, double theta) const {
  return actuator_point_B(i) +
         config_.geometry.upper_arm *
             (std::cos(theta) * e_[i] - std::sin(theta) * Eigen::Vector3d::UnitZ());
}

bool DeltaRobot::ElbowTrig(int i, const Eigen::Vector3d& p_B, double* cos_th,
                           double* minus_sin_th) const {
  // The elbow of Section 2 without a transcendental call: with
  // psi = atan2(b, a) and alpha = acos(K / rho), th = -(psi + alpha), so
  // cos th = cos psi cos alpha - sin psi sin alpha and
  // -sin th = sin psi cos alpha + cos psi sin alpha, where cos psi = a/rho,
  // sin psi = b/rho, cos alpha = K/rho, sin alpha = sqrt(1 - (K/rho)^2) >= 0
  // (acos lies in [0, pi]). The same point as Elbow_B(i, th) up to
  // rounding (delta_robot_test checks 1e-12), about 5x faster.
  const DeltaGeometry& g = config_.geometry;
  const Eigen::Vector3d d = p_B + (g.plate_radius - g.base_radius) * e_[i];
  const double a = d.dot(e_[i]), b = d.z();
  const double rho = std::sqrt(a * a + b * b);
  const double K = (d.squaredNorm() + g.upper_arm * g.upper_arm - g.lower_arm * g.lower_arm) /
                   (2.0 * g.upper_arm);
  if (!(std::abs(K) <= rho)) return false;
  double c_psi = 1.0, s_psi = 0.0, c_alpha = 0.0;
  if (rho > 0.0) {
    c_psi = a / rho;
    s_psi = b / rho;
    c_alpha = K / rho;
  }
  const double s_alpha = std::sqrt(std::max(0.0, 1.0 - c_alpha * c_alpha));
  *cos_th = c_psi * c_alpha - s_psi * s_alpha;
  *minus_sin_th = s_psi * c_alpha + c_psi * s_alpha;
  return true;
}

namespace {

// Lower arm i's box of docs/cell-model.md Section 3 from its elbow E, plate
// joint P and actuator axis t, all in one frame (B, or W for Bodies).
void ArmBox(const Eigen::Vector3d& E, const Eigen::Vector3d& P, const Eigen::Vector3d& t,
            const DeltaGeometry& g, Obb* box) {
  const double L = g.lower_arm, w = g.lower_arm_width, r = g.rod_radius;
  // Spec Section 3, literally: u = (P - E) / L (|P - E| = L by the IK).
  const Eigen::Vector3d u = (P - E) / L;
  const double tu = t.dot(u);
  Eigen::Vector3d v = t - tu * u;
  const double v_norm = v.norm();
  // |tu| < 1 on every reachable workspace (tu = (t_i . p) / L and the
  // workspace is far smaller than the arm); the fallback only keeps the
  // axes orthonormal if a caller goes beyond it.
  if (v_norm > 1e-12) {
    v /= v_norm;
  } else {
    v = u.unitOrthogonal();
  }
  box->center = 0.5 * (E + P);
  box->axes.col(0) = u;
  box->axes.col(1) = v;
  box->axes.col(2) = u.cross(v);
  const double s = std::sqrt(std::max(0.0, 1.0 - tu * tu));
  box->half = Eigen::Vector3d(0.5 * L + 0.5 * w * std::abs(tu) + r, 0.5 * w * s + r, r);
}

}  // namespace

bool DeltaRobot::Bodies_B(const Eigen::Vector3d& p_B, BodySet* out) const {
  const DeltaGeometry& g = config_.geometry;
  for (int i = 0; i < 3; ++i) {
    double cos_th, minus_sin_th;
    if (!ElbowTrig(i, p_B, &cos_th, &minus_sin_th)) return false;
    const Eigen::Vector3d E =
        actuator_point_B(i) +
        g.upper_arm * (cos_th * e_[i] + minus_sin_th * Eigen::Vector3d::UnitZ());
    ArmBox(E, p_B + g.plate_radius * e_[i], t_[i], g, &out->body[i]);
  }
  int k = 3;
  for (const ToolBox& tool : config_.tools) {
    if (k >= kMaxBodies) break;  // REQUIRES tools.size() <= kMaxTools
    Obb& box = out->body[k++];
    box.center = p_B + Eigen::Vector3d(tool.center[0], tool.center[1], tool.center[2]);
    box.axes.setIdentity();
    box.half = Eigen::Vector3d(tool.half_extents[0], tool.half_extents[1], tool.half_extents[2]);
  }
  out->count = k;
  return true;
}

bool DeltaRobot::ArmBody(int i, const Eigen::Vector3d& p_B, const Eigen::Vector3d& p_W,
                         Obb* box) const {
  // Bodies_B's arithmetic for the elbow (in B, where it is defined), then
  // the box from W's vectors.
  const DeltaGeometry& g = config_.geometry;
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();  // a yaw keeps W's z
  double cos_th, minus_sin_th;
  if (!ElbowTrig(i, p_B, &cos_th, &minus_sin_th)) return false;
  const Eigen::Vector3d E = actuator_W_[i] + g.upper_arm * (cos_th * e_W_[i] + minus_sin_th * z);
  ArmBox(E, p_W + g.plate_radius * e_W_[i], t_W_[i], g, box);
  return true;
}

void DeltaRobot::ToolBody(int j, const Eigen::Vector3d& p_W, Obb* box) const {
  const ToolBox& tool = config_.tools[j];
  box->center = p_W + tool_center_W_[j];
  box->axes = X_WB_.linear();
  box->half = Eigen::Vector3d(tool.half_extents[0], tool.half_extents[1], tool.half_extents[2]);
}

uint32_t DeltaRobot::ArmBodies(const ArmRequest* requests, int n) {
  if (n <= 0) return 0;
  ArmLaneJob jobs[kMaxArmLaneJobs];
  for (int j = 0; j < n; ++j) {
    const ArmRequest& r = requests[j];
    jobs[j] = {&r.robot->arm_[r.arm], r.p_B->data(),     r.p_W->data(),
               r.box->center.data(),  r.box->axes.data(), r.box->half.data()};
  }
  // GCC cannot see that the loop above wrote jobs[0..n) (n >= 1).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
  const uint64_t lanes = ArmBoxLanes(jobs, n);
#pragma GCC diagnostic pop
  uint32_t reach = 0;
  for (int j = 0; j < n; ++j) {
    bool ok = lanes >> (2 * j) & 1;
    if (lanes >> (2 * j + 1) & 1) {  // a rare branch: ArmBody itself
      const ArmRequest& r = requests[j];
      ok = r.robot->ArmBody(r.arm, *r.p_B, *r.p_W, r.box);
    }
    reach |= uint32_t{ok} << j;
  }
  return reach;
}

bool DeltaRobot::Bodies(const Eigen::Vector3d& p_B, BodySet* out) const {
  const Eigen::Vector3d p_W = X_WB_ * p_B;
  const ArmRequest arms[3] = {{this, 0, &p_B, &p_W, &out->body[0]},
                              {this, 1, &p_B, &p_W, &out->body[1]},
                              {this, 2, &p_B, &p_W, &out->body[2]}};
  if (ArmBodies(arms, 3) != 7) return false;
  int k = 3;
  for (size_t j = 0; j < config_.tools.size(); ++j) {
    if (k >= kMaxBodies) break;  // REQUIRES tools.size() <= kMaxTools
    ToolBody(static_cast<int>(j), p_W, &out->body[k++]);
  }
  out->count = k;
  return true;
}

Obb DeltaRobot::ToWorld(const Obb& box_B) const {
  Obb box_W;
  box_W.center = X_WB_ * box_B.center;
  box_W.axes = X_WB_.linear() * box_B.axes;
  box_W.half = box_B.half;
  return box_W;
}

}  // namespace ctab
