# ctab_config: the cell config loader (spec Section 1). yaml-cpp stays private
# so nothing that links ctab_config sees yaml-cpp headers.
find_package(yaml-cpp REQUIRED)

add_library(ctab_config STATIC
  cell_config.cc
  config_hash.cc
  layout_names.cc
  reachability.cc
)
target_link_libraries(ctab_config PUBLIC ctab_common PRIVATE yaml-cpp)
target_compile_features(ctab_config PUBLIC cxx_std_20)
