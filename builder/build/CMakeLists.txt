# ctab_builder: sampling, layouts, slice clustering, symmetry, table writer.
# SuiteSparse (CXSparse) for the slice clustering's S * S^T; Debian ships no
# CMake package for it in 5.12, so find it by hand.
find_library(CTAB_CXSPARSE_LIB NAMES cxsparse REQUIRED)
find_path(CTAB_SUITESPARSE_INCLUDE NAMES suitesparse/cs.h REQUIRED)
find_package(OpenMP REQUIRED)

add_library(ctab_builder STATIC
  slice_cluster.cc
  symmetry.cc
  monotonicity.cc
  # Sampler stages, one file each (see each header's comment).
  robot_cells.cc
  pair_space.cc
  node_list.cc
  culling_pyramid.cc
  sampler.cc
  condense.cc
  brute_force.cc
  layout_encode.cc
  shard_plan.cc
  shard_file.cc
  merge.cc
  build_table.cc
)
target_include_directories(ctab_builder PRIVATE ${CTAB_SUITESPARSE_INCLUDE})
target_link_libraries(ctab_builder PUBLIC ctab_model ctab_config ctab_common OpenMP::OpenMP_CXX
  PRIVATE ${CTAB_CXSPARSE_LIB})
target_compile_definitions(ctab_builder PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")

# The table writer (runtime engineer): ctab_common and the standard library
# only, so runtime tests and tools can write tables without the builder's
# dependencies. ctab_builder users get it through ctab_table_writer.
add_library(ctab_table_writer STATIC table_writer.cc)
target_link_libraries(ctab_table_writer PUBLIC ctab_common)

# Distribution (procs engineer): progress display, worker process pool,
# robot cells shared between shards and processes.
target_sources(ctab_builder PRIVATE progress.cc process_pool.cc robot_cells_file.cc shard_computer.cc)
# MPI builds in their own library, so only ctab-build links MPI.
if(CTAB_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    add_library(ctab_mpi_build STATIC mpi_build.cc)
    target_link_libraries(ctab_mpi_build PUBLIC ctab_builder MPI::MPI_CXX)
  else()
    message(WARNING "CTAB_WITH_MPI: MPI not found; ctab-build is built without --mpi")
  endif()
endif()
