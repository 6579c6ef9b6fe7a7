# The shared libxxhash is the reference the inline Xxh64 is compared with
# (tests only; libctab does not link it).
find_library(XXHASH_LIBRARY NAMES xxhash REQUIRED)
ctab_add_test(ctab_common_test
  SOURCES morton_test.cc query_text_test.cc xxhash64_test.cc grid_test.cc
  LIBS ctab_common ${XXHASH_LIBRARY})
ctab_add_test(atomic_file_test SOURCES atomic_file_test.cc LIBS ctab_atomic_file)
add_subdirectory(format)
add_subdirectory(model)
add_subdirectory(trust)
