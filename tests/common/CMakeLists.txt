# libxxhash is the reference for our own XXH64 (tests only; the runtime does
# not link it).
find_library(XXHASH_LIBRARY NAMES xxhash REQUIRED)
ctab_add_test(ctab_common_test
  SOURCES morton_test.cc query_text_test.cc xxhash64_test.cc grid_test.cc
  LIBS ctab_common ${XXHASH_LIBRARY})
add_subdirectory(format)
add_subdirectory(model)
add_subdirectory(trust)
