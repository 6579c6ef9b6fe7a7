# ctab-build. Each command is a cmd_<name>.cc; add yours to this list.
add_executable(ctab-build
  ctab_build_main.cc
  build_flags.cc
  cmd_build.cc
  cmd_merge.cc
  cmd_shard.cc
  cmd_report.cc
  cmd_verify.cc
  cmd_exact.cc
)
target_compile_definitions(ctab-build PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")
target_link_libraries(ctab-build PRIVATE ctab_common)
target_link_libraries(ctab-build PRIVATE ctab_builder ctab_table_writer)
# exact (cmd_exact.cc): the exact collision check.
target_link_libraries(ctab-build PRIVATE ctab_model)
# verify (cmd_verify.cc): queries through the runtime C API, checks with ctab_model.
target_link_libraries(ctab-build PRIVATE ctab_runtime ctab_model)
# --mpi (cmd_build.cc): only when ctab_mpi_build exists (CTAB_WITH_MPI and MPI found).
if(TARGET ctab_mpi_build)
  target_link_libraries(ctab-build PRIVATE ctab_mpi_build)
  target_compile_definitions(ctab-build PRIVATE CTAB_WITH_MPI=1)
endif()
# publish (cmd_publish.cc): only with the DDS service (runtime/dds, ctab_dds).
if(TARGET ctab_dds)
  target_sources(ctab-build PRIVATE cmd_publish.cc)
  target_link_libraries(ctab-build PRIVATE ctab_dds)
  target_compile_definitions(ctab-build PRIVATE CTAB_WITH_DDS_PUBLISH=1)
endif()
