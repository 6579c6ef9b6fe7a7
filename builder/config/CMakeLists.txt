# ctab_config: the cell config loader (docs/cell-model.md, Section 1): YAML
# in, a validated CellConfig (common/model/cell.h) out. yaml-cpp stays
# private so nothing that links ctab_config sees its headers.
find_package(yaml-cpp REQUIRED)
add_library(ctab_config STATIC
  cell_config.cc
  config_keys.cc
  layout_names.cc
  reachability.cc
)
target_link_libraries(ctab_config PUBLIC ctab_model ctab_common PRIVATE yaml-cpp)
target_compile_features(ctab_config PUBLIC cxx_std_20)
