# ctab-sim: the simulated packaging cell. Its own binary: it needs the exact
# model (ctab_model, Eigen), which the runtime must not link, and the DDS
# client (ctab_dds).
if(NOT TARGET ctab_dds OR NOT TARGET ctab_model)
  message(STATUS "ctab-sim not built (needs ctab_dds and ctab_model)")
  return()
endif()
add_library(ctab_sim STATIC
  cell_sim.cc
  query_backend.cc
)
target_link_libraries(ctab_sim PUBLIC ctab_model ctab_config ctab_dds ctab_runtime ctab_common)
add_executable(ctab-sim sim_main.cc)
target_link_libraries(ctab-sim PRIVATE ctab_sim)
