# ctab_distribute: a build over worker processes on this machine (process
# pool, local_build) or over MPI ranks (mpi_build, only with MPI), and
# Ctrl-C handling.
add_library(ctab_distribute STATIC
  interrupt.cc
  process_pool.cc
  local_build.cc
)
target_link_libraries(ctab_distribute PUBLIC ctab_shard ctab_atomic_file ctab_common)
set(CTAB_HAVE_MPI OFF CACHE INTERNAL "ctab_distribute carries mpi_build")
if(CTAB_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    target_sources(ctab_distribute PRIVATE mpi_build.cc)
    target_link_libraries(ctab_distribute PUBLIC MPI::MPI_CXX)
    target_compile_definitions(ctab_distribute PUBLIC CTAB_WITH_MPI=1)
    set(CTAB_HAVE_MPI ON CACHE INTERNAL "ctab_distribute carries mpi_build")
  else()
    set(CTAB_HAVE_MPI OFF CACHE INTERNAL "ctab_distribute carries mpi_build")
    message(WARNING "CTAB_WITH_MPI: MPI not found; ctab-build is built without --mpi")
  endif()
endif()
