# Repository hygiene: every path a tracked file names lies inside the
# repository.
add_test(NAME repo_outside_paths_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/outside_paths_test.sh ${PROJECT_SOURCE_DIR})
# configs/dds-realtime.xml stays configs/dds-loopback.xml plus its real-time
# blocks.
add_test(NAME repo_dds_realtime_config_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dds_realtime_config_test.sh ${PROJECT_SOURCE_DIR})
