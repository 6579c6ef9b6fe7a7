# ctab_encode: a pair's sampled nodes to its stored layout: condensation,
# 5D intervals and 4D slices, slice clustering, symmetry folding.
# SuiteSparse (CXSparse) for the clustering's S * S^T; Debian ships no CMake
# package for it in 5.12, so find it by hand.
find_library(CTAB_CXSPARSE_LIB NAMES cxsparse REQUIRED)
find_path(CTAB_SUITESPARSE_INCLUDE NAMES suitesparse/cs.h REQUIRED)
add_library(ctab_encode STATIC
  condense.cc
  layout_encode.cc
  slice_cluster.cc
  symmetry.cc
)
target_include_directories(ctab_encode PRIVATE ${CTAB_SUITESPARSE_INCLUDE})
target_link_libraries(ctab_encode PUBLIC ctab_sample ctab_config ctab_format ctab_common
  PRIVATE ${CTAB_CXSPARSE_LIB})
