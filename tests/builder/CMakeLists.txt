foreach(stage config swept sample encode shard report tools)
  add_subdirectory(${stage})
endforeach()
