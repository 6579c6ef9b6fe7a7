foreach(stage config swept sample encode shard report batch tools)
  add_subdirectory(${stage})
endforeach()
