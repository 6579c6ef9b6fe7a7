find_package(PkgConfig)
ctab_add_test(ctab_common_test
  SOURCES morton_test.cc query_text_test.cc xxhash64_test.cc grid_test.cc
  LIBS ctab_common)
