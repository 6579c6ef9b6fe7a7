# The builder, one library per stage in pipeline order:
#   config -> swept -> sample -> encode -> shard -> distribute, and report.
# tools/ holds ctab-build (commands, console progress, flag parsing).
find_package(OpenMP REQUIRED)
foreach(stage config swept sample encode shard distribute report tools)
  add_subdirectory(${stage})
endforeach()
