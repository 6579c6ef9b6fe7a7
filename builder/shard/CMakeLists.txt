# ctab_shard: a build cut into shards by Morton prefix: the plan, one shard
# computed into a self-describing shard file, the merge of a complete set,
# and BuildTable (every shard in this process).
add_library(ctab_shard STATIC
  shard_plan.cc
  shard_file.cc
  shard_computer.cc
  merge.cc
  build_table.cc
)
target_link_libraries(ctab_shard PUBLIC ctab_encode ctab_sample ctab_format ctab_common
  OpenMP::OpenMP_CXX)
target_compile_definitions(ctab_shard PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")
