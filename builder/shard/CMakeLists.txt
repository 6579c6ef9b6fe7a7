# ctab_shard: a build cut into shards by Morton prefix: the plan, one shard
# computed into a self-describing shard file, the merge of a complete set,
# BuildTable (every shard in this process), and the three-valued stage run
# on the merged table (three_valued.h).
add_library(ctab_shard STATIC
  shard_plan.cc
  shard_file.cc
  shard_computer.cc
  merge.cc
  build_table.cc
  three_valued.cc
)
target_link_libraries(ctab_shard PUBLIC ctab_encode ctab_sample ctab_format ctab_common
  OpenMP::OpenMP_CXX)
target_compile_definitions(ctab_shard PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")
