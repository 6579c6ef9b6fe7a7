# ctab_common: standard-library primitives both sides share (Status, Morton
# codes, the grid mapping, little-endian coding, XXH64, query text).
add_library(ctab_common STATIC
  status.cc
  morton.cc
  query_text.cc
  xxhash64.cc
)
target_include_directories(ctab_common PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(ctab_common PUBLIC cxx_std_20)
# XXH64 is xxHash's header (libxxhash-dev) compiled inline: a build-time
# dependency only, nothing to link (xxhash64.cc).
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
target_include_directories(ctab_common PRIVATE ${XXHASH_INCLUDE_DIR})

# ctab_atomic_file: write a file atomically (temporary file, fsync, rename,
# fsync the directory). Kept out of ctab_common, which libctab carries: the
# runtime library writes no files.
add_library(ctab_atomic_file STATIC atomic_file.cc)
target_link_libraries(ctab_atomic_file PUBLIC ctab_common)

add_subdirectory(cli)
add_subdirectory(format)
add_subdirectory(model)
add_subdirectory(trust)
