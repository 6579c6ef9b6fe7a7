# ctab_tools: what the commands share: the console's progress display and
# build timeline, and the table flags (on common/cli). ctab-build: the builder's commands,
# one cmd_<name>.cc each.
add_library(ctab_tools STATIC
  build_flags.cc
  progress.cc
)
target_link_libraries(ctab_tools PUBLIC ctab_cli ctab_distribute ctab_shard ctab_config ctab_common)

add_executable(ctab-build
  ctab_build_main.cc
  cmd_build.cc
  cmd_merge.cc
  cmd_shard.cc
  cmd_report.cc
  cmd_verify.cc
  cmd_exact.cc
  cmd_batch.cc
  cmd_catalogue.cc
  cmd_keygen.cc
  cmd_sign.cc
  table_signing.cc
)
target_compile_definitions(ctab-build PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")
# verify queries through the runtime's C API and checks with the exact model.
target_link_libraries(ctab-build PRIVATE ctab_cli ctab_batch ctab_tools ctab_distribute ctab_shard ctab_report ctab_swept
  ctab_config ctab_format ctab_model ctab_runtime ctab_trust ctab_atomic_file ctab_common)
# publish: only with the DDS service (runtime/dds, ctab_dds).
if(TARGET ctab_dds)
  target_sources(ctab-build PRIVATE cmd_publish.cc)
  target_link_libraries(ctab-build PRIVATE ctab_dds)
  target_compile_definitions(ctab-build PRIVATE CTAB_WITH_DDS_PUBLISH=1)
endif()
