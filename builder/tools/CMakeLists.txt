# ctab-build. Each command is a cmd_<name>.cc; add yours to this list.
add_executable(ctab-build
  ctab_build_main.cc
)
target_compile_definitions(ctab-build PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")
target_link_libraries(ctab-build PRIVATE ctab_common)
