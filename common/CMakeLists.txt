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

add_subdirectory(format)
add_subdirectory(model)
add_subdirectory(trust)
