# ctab-build. Each command is a cmd_<name>.cc; add yours to this list.
add_executable(ctab-build
  ctab_build_main.cc
)
target_compile_definitions(ctab-build PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")
target_link_libraries(ctab-build PRIVATE ctab_common)
# publish (cmd_publish.cc): only with the DDS service (runtime/dds, ctab_dds).
if(TARGET ctab_dds)
  target_sources(ctab-build PRIVATE cmd_publish.cc)
  target_link_libraries(ctab-build PRIVATE ctab_dds)
  target_compile_definitions(ctab-build PRIVATE CTAB_WITH_DDS_PUBLISH=1)
endif()
