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

# ctab_builder: the progress and process-pool tests exercise the library
# directly; the others only run the binary.
foreach(test build_identical_test build_merge_refusal_test build_fault_test
        build_progress_test build_process_pool_test build_mpi_test)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${test}.cc)
    ctab_add_test(${test} SOURCES ${test}.cc LIBS ctab_build_test_util ctab_builder
                  LABELS integration)
    add_dependencies(${test} ctab-build)
  endif()
endforeach()
