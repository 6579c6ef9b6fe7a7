# ctab_common: what both the builder and the runtime need, standard library only.
add_library(ctab_common STATIC
  status.cc
  morton.cc
  query_text.cc
  xxhash64.cc
)
target_include_directories(ctab_common PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(ctab_common PUBLIC cxx_std_20)
