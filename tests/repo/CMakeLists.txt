# Repository hygiene: every path a tracked file names lies inside the
# repository.
add_test(NAME repo_outside_paths_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/outside_paths_test.sh ${PROJECT_SOURCE_DIR})
