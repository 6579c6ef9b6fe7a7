# ctab_model: the exact model of docs/cell-model.md: the cell as plain values,
# its hash, Delta3 inverse kinematics and bodies, the separating axis test
# and the exact check of a configuration. Eigen is header-only.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(ctab_model STATIC
  config_hash.cc
  obb.cc
  sat.cc
  sat_lanes.cc
  sat_lanes_avx.cc
  arm_lanes.cc
  arm_lanes_avx.cc
  delta_robot.cc
  exact_check.cc
  table_model.cc
)
target_link_libraries(ctab_model PUBLIC ctab_common Eigen3::Eigen)
# No fused multiply-add, whatever flags a build adds: the arm lanes
# (arm_lanes.h) and the scalar model must round every product alike.
target_compile_options(ctab_model PRIVATE -ffp-contract=off)
