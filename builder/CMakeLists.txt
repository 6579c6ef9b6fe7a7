# The builder, one library per stage in pipeline order:
#   config -> swept -> sample -> encode -> shard -> distribute, and report;
#   batch builds every table of a line's manifest.
# tools/ holds ctab-build (commands, console progress, flag parsing).
find_package(OpenMP REQUIRED)
foreach(stage config swept sample encode shard distribute report batch tools)
  add_subdirectory(${stage})
endforeach()
