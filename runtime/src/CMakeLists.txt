# libctab: the runtime (open + verify, query engine, C API). Links only the
# C++ standard library and ctab_common; tests/runtime checks that with
# readelf (no Eigen, FCL, OpenMP, SuiteSparse, yaml-cpp).
set(CTAB_RUNTIME_SOURCES
  c_api.cc
  fast_query.cc
  file_bytes.cc
  motion.cc
  pair_bitmap.cc
  pair_directory.cc
  table.cc
  table_reader.cc
)

# One object library compiled once (PIC) for both the static and the shared
# library; ctab_common's objects are folded into both so libctab.so is
# self-contained.
add_library(ctab_runtime_objects OBJECT ${CTAB_RUNTIME_SOURCES})
target_include_directories(ctab_runtime_objects PUBLIC
  ${PROJECT_SOURCE_DIR}/runtime/include ${PROJECT_SOURCE_DIR})
target_compile_features(ctab_runtime_objects PUBLIC cxx_std_20)

add_library(ctab_runtime STATIC $<TARGET_OBJECTS:ctab_runtime_objects>)
set_target_properties(ctab_runtime PROPERTIES OUTPUT_NAME ctab)
target_include_directories(ctab_runtime PUBLIC
  ${PROJECT_SOURCE_DIR}/runtime/include ${PROJECT_SOURCE_DIR})
target_link_libraries(ctab_runtime PUBLIC ctab_common)

add_library(ctab_runtime_shared SHARED $<TARGET_OBJECTS:ctab_runtime_objects>)
set_target_properties(ctab_runtime_shared PROPERTIES OUTPUT_NAME ctab
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(ctab_runtime_shared PUBLIC
  ${PROJECT_SOURCE_DIR}/runtime/include ${PROJECT_SOURCE_DIR})
# ctab_common is static and PIC (CMAKE_POSITION_INDEPENDENT_CODE); link it
# whole so the shared library carries Morton, XXH64 and Status itself.
target_link_libraries(ctab_runtime_shared PRIVATE
  "$<LINK_LIBRARY:WHOLE_ARCHIVE,ctab_common>")
