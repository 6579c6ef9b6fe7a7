# ctab_model: the Delta3 robot model (IK, bodies), the separating axis test,
# cell-swept bodies and the exact collision check (spec Sections 2-4, 6).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(ctab_model STATIC
  obb.cc
  sat.cc
  delta_robot.cc
  swept_bodies.cc
  exact_check.cc
)
target_link_libraries(ctab_model PUBLIC ctab_config ctab_common Eigen3::Eigen)
