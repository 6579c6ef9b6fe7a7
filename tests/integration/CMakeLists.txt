# Integration tests: run the built ctab-build (and mpirun) as child processes.
# Each test target depends on ctab-build so that building the test builds
# the binary it runs.
if(NOT TARGET ctab-build)
  return()
endif()

add_library(ctab_build_test_util STATIC build_test_util.cc)
target_include_directories(ctab_build_test_util PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(ctab_build_test_util PRIVATE
  CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CTAB_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_compile_features(ctab_build_test_util PUBLIC cxx_std_20)

# ctab_tools: the progress and process-pool tests exercise the library
# directly; the others only run the binary.
foreach(test build_identical_test build_merge_refusal_test build_fault_test build_robot_cells_test
        build_progress_test build_process_pool_test build_mpi_test query_parity_test)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${test}.cc)
    ctab_add_test(${test} SOURCES ${test}.cc LIBS ctab_build_test_util ctab_tools
                  LABELS integration)
    add_dependencies(${test} ctab-build)
    if(TARGET ctab)
      add_dependencies(${test} ctab)
    endif()
  endif()
endforeach()

# A cell whose robots never meet: the build's refusal, and the table of a
# listed pair opened through the C API.
if(TARGET ctab_runtime)
  ctab_add_test(build_unmet_pairs_test SOURCES build_unmet_pairs_test.cc
                LIBS ctab_build_test_util ctab_runtime LABELS integration)
  add_dependencies(build_unmet_pairs_test ctab-build)
endif()

# The MPI dispatcher with trivial tasks: its own main (MPI_Init), launched by
# mpirun with 1 rank (rank 0 computes everything) and 3 ranks (dispatcher
# plus two workers), shared memory transports only.
if(CTAB_HAVE_MPI AND MPIEXEC_EXECUTABLE)
  add_executable(build_mpi_tasks_test build_mpi_tasks_test.cc)
  target_link_libraries(build_mpi_tasks_test PRIVATE ctab_distribute GTest::gtest)
  foreach(ranks 1 3)
    add_test(NAME build_mpi_tasks_test_np${ranks}
      COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe --allow-run-as-root -np ${ranks}
              $<TARGET_FILE:build_mpi_tasks_test>)
    set_tests_properties(build_mpi_tasks_test_np${ranks} PROPERTIES
      LABELS integration TIMEOUT 120
      ENVIRONMENT "OMPI_MCA_btl=self,vader;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_btl_tcp_if_include=lo;OMPI_MCA_oob_tcp_if_include=lo")
  endforeach()
endif()

# Batch builds as processes: incremental skips and rebuilds, byte identity
# with one-by-one builds, Ctrl-C mid-batch, the catalogue and its command.
ctab_add_test(batch_build_test SOURCES batch_build_test.cc
              LIBS ctab_build_test_util ctab_batch LABELS integration)
add_dependencies(batch_build_test ctab-build)
