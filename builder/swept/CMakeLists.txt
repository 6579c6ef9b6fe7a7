# ctab_swept: cell-swept bodies (docs/swept-bodies.md), their inner
# counterpart the core bodies, and the pair plan built on the swept bodies
# (which robot pairs can ever meet).
add_library(ctab_swept STATIC
  swept_bodies.cc
  core_bodies.cc
  elbow_arc.cc
  moving_bodies.cc
  pair_plan.cc
)
target_link_libraries(ctab_swept PUBLIC ctab_model ctab_common)
