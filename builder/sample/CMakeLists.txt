# ctab_sample: stage 1-3 of a build: every robot cell's swept bodies (and
# the file that hands them to workers), a pair's 6D space, the culling
# pyramid, the SAT lanes, the fast sampler and its brute-force reference,
# the colliding subset of three-valued tables (colliding_cells.h) and
# their per-robot-cell body bounds (cell_bounds.h).
add_library(ctab_sample STATIC
  robot_cells.cc
  robot_cells_file.cc
  pair_space.cc
  node_list.cc
  culling_pyramid.cc
  sampler.cc
  brute_force.cc
  colliding_cells.cc
  cell_bounds.cc
)
target_link_libraries(ctab_sample PUBLIC ctab_swept ctab_config ctab_model ctab_common
  OpenMP::OpenMP_CXX)
target_compile_definitions(ctab_sample PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")
