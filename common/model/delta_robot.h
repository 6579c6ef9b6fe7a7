// A Delta3 robot of docs/cell-model.md Sections 2 and 3: inverse kinematics (elbow-out
// branch) and its bodies (three lower-arm boxes, then the tool boxes), all
// mapped to the world frame W by X_WB = (mount.position, Rz(yaw)).
//
// Thread safety: const methods are safe to call concurrently.
#ifndef CTAB_COMMON_MODEL_DELTA_ROBOT_H_
#define CTAB_COMMON_MODEL_DELTA_ROBOT_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>

#include "common/model/arm_lanes.h"
#include "common/model/cell.h"
#include "common/model/obb.h"

namespace ctab {

class DeltaRobot;

// One lower arm for DeltaRobot::ArmBodies: arm `arm` (0..2) of `robot` at
// TCP *p_B (B) and *p_W (= robot->X_WB() * *p_B), into *box.
struct ArmRequest {
  const DeltaRobot* robot;
  int arm;
  const Eigen::Vector3d* p_B;
  const Eigen::Vector3d* p_W;
  Obb* box;
};

class DeltaRobot {
 public:
  // REQUIRES: config validated (LoadCellConfig), tools.size() <= kMaxTools.
  explicit DeltaRobot(const RobotConfig& config);

  const RobotConfig& config() const { return config_; }
  const std::string& name() const { return config_.name; }
  int body_count() const { return 3 + static_cast<int>(config_.tools.size()); }
  const Eigen::Isometry3d& X_WB() const { return X_WB_; }

  // Arm i's frame vectors in B (docs/cell-model.md Section 2).
  const Eigen::Vector3d& e(int i) const { return e_[i]; }
  const Eigen::Vector3d& t(int i) const { return t_[i]; }
  Eigen::Vector3d actuator_point_B(int i) const { return config_.geometry.base_radius * e_[i]; }

  // Elbow angles th_i for TCP p_B; false if p_B is not reachable
  // (|K| > rho for some arm).
  bool InverseKinematics(const Eigen::Vector3d& p_B, Eigen::Vector3d* theta) const;
  // Elbow E_i in B for angle th.
  Eigen::Vector3d Elbow_B(int i, double theta) const;

  // Bodies in W at TCP p_B: body 0..2 lower arms, 3.. tools. False if
  // p_B is unreachable (out is then unspecified). The elbow as Bodies_B
  // computes it; the boxes built directly in W from the arm vectors mapped
  // once to W, so they equal ToWorld(Bodies_B) up to rounding (O(1e-16) m
  // per metre from the base origin).
  bool Bodies(const Eigen::Vector3d& p_B, BodySet* out) const;
  // Body i of Bodies(p_B) alone, bit for bit (Bodies is built from
  // ArmBodies, which gives these bits, and ToolBody):
  // lower arm i (0..2; false if arm i cannot reach p_B) or tool i - 3.
  // p_W must be X_WB() * p_B. For checks that need only some bodies.
  bool ArmBody(int i, const Eigen::Vector3d& p_B, const Eigen::Vector3d& p_W, Obb* box) const;
  void ToolBody(int j, const Eigen::Vector3d& p_W, Obb* box) const;
  // ArmBody for requests[0..n) of any robots (n <= kMaxArmLaneJobs), bit
  // for bit, with the arms computed side by side (arm_lanes.h). Bit j of
  // the result: request j's arm reaches its TCP (its box is written).
  static uint32_t ArmBodies(const ArmRequest* requests, int n);
  // What ArmBody reads of arm i (arm_lanes.h).
  const ArmConstants& arm_constants(int i) const { return arm_[i]; }
  // The same in B (no mount transform), for tests and swept bodies.
  bool Bodies_B(const Eigen::Vector3d& p_B, BodySet* out) const;

  // Maps a box from B to W.
  Obb ToWorld(const Obb& box_B) const;

 private:
  // cos th_i and -sin th_i of the elbow at TCP p_B; false if unreachable.
  bool ElbowTrig(int i, const Eigen::Vector3d& p_B, double* cos_th, double* minus_sin_th) const;

  RobotConfig config_;
  Eigen::Isometry3d X_WB_;
  Eigen::Vector3d e_[3], t_[3];
  // The same in W (the actuator points as points, the rest as directions),
  // and the tools' centres and axes in W's orientation.
  Eigen::Vector3d e_W_[3], t_W_[3], actuator_W_[3];
  std::array<Eigen::Vector3d, kMaxTools> tool_center_W_{};
  ArmConstants arm_[3];
};

}  // namespace ctab

#endif  // CTAB_COMMON_MODEL_DELTA_ROBOT_H_
