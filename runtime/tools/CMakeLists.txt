# ctab: the runtime's command-line tool (query, info; serve comes with DDS).
# Each command is a cmd_<name>.cc; add yours here and in ctab_main.cc.
add_executable(ctab
  ctab_main.cc
  cmd_info.cc
  cmd_query.cc
)
target_compile_definitions(ctab PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")
# ctab_trust: `ctab info --trust` checks signatures (libsodium; libctab does not).
target_link_libraries(ctab PRIVATE ctab_runtime ctab_trust ctab_common ctab_cli)
