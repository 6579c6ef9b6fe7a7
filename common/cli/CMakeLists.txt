# ctab_cli: the command lines of every binary (CLI11, header-only from
# Debian's libcli11-dev) with the shared options, ranges and exit codes.
# Tools only: libctab does not carry it.
find_package(CLI11 2.1 CONFIG REQUIRED)
add_library(ctab_cli STATIC cli.cc dispatch.cc)
target_include_directories(ctab_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(ctab_cli PUBLIC cxx_std_20)
target_link_libraries(ctab_cli PUBLIC CLI11::CLI11)
