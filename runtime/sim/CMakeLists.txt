# ctab-sim: the simulated packaging cell, a client of the runtime (in process
# through the C API, or over DDS). Its own binary: it needs the exact model
# (ctab_model, Eigen) and the config loader (ctab_config, yaml-cpp), which
# libctab must not link, and the DDS client (ctab_dds).
if(NOT TARGET ctab_dds)
  message(STATUS "ctab-sim not built (needs ctab_dds)")
  return()
endif()
add_library(ctab_sim STATIC
  cell_sim.cc
  cell_layout.cc
  robot_motion.cc
  priority_order.cc
  query_backend.cc
  answer_audit.cc
  exact_predictor.cc
  exact_comparison.cc
)
target_link_libraries(ctab_sim PUBLIC ctab_swept ctab_model ctab_config ctab_dds ctab_runtime
  ctab_common)
add_executable(ctab-sim sim_main.cc)
target_link_libraries(ctab-sim PRIVATE ctab_sim ctab_cli)
