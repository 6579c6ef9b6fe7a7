# ctab_batch: batch builds of a line's cells and variants: the manifest,
# the table key, the catalogue (and its JSON writer), the batch's progress
# share, the verify of each table, and the batch itself (in process, in
# worker processes, or over MPI ranks).
find_package(yaml-cpp REQUIRED)
add_library(ctab_batch STATIC
  json_writer.cc
  manifest.cc
  table_key.cc
  catalogue.cc
  batch_progress.cc
  table_verify.cc
  batch_build.cc
)
# ctab_tools for the build flags the workers are given and the build time.
target_link_libraries(ctab_batch PUBLIC ctab_tools ctab_distribute ctab_shard ctab_swept
  ctab_config ctab_format ctab_common PRIVATE yaml-cpp)
target_compile_definitions(ctab_batch PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")
# The batch over MPI ranks, where ctab_distribute carries mpi_build.
if(CTAB_HAVE_MPI)
  target_sources(ctab_batch PRIVATE batch_mpi.cc)
endif()
