# The builder: config, robot model, sampling, layouts, table writer, ctab-build.
# Each stage is its own library so tests link only what they exercise.
foreach(part config model build tools sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
