# libctab: the runtime (open + verify, query engine, the exact model for
# boundary cells, C API). Links only the C++ standard library and ctab_common; tests/runtime checks that with
# readelf (no Eigen, FCL, OpenMP, SuiteSparse, yaml-cpp).
set(CTAB_RUNTIME_SOURCES
  c_api.cc
  fast_query.cc
  file_bytes.cc
  motion.cc
  motion_advance.cc
  motion_coarse.cc
  pair_bitmap.cc
  pair_directory.cc
  table.cc
  table_reader.cc
  model_reader.cc
  exact_fallback.cc
)
# The exact model (common/model) is compiled into libctab too: a
# three-valued table's boundary cells are answered by it (exact_fallback.h).
# It needs only the standard library and Eigen, which is header-only. Its
# symbols, and Eigen's instantiations, are hidden in the shared library:
# they are not part of the API (tests/runtime/link_check.cmake).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
set(CTAB_RUNTIME_MODEL_SOURCES
  ${PROJECT_SOURCE_DIR}/common/model/config_hash.cc
  ${PROJECT_SOURCE_DIR}/common/model/obb.cc
  ${PROJECT_SOURCE_DIR}/common/model/sat.cc
  ${PROJECT_SOURCE_DIR}/common/model/sat_lanes.cc
  ${PROJECT_SOURCE_DIR}/common/model/sat_lanes_avx.cc
  ${PROJECT_SOURCE_DIR}/common/model/arm_lanes.cc
  ${PROJECT_SOURCE_DIR}/common/model/arm_lanes_avx.cc
  ${PROJECT_SOURCE_DIR}/common/model/delta_robot.cc
  ${PROJECT_SOURCE_DIR}/common/model/exact_check.cc
  ${PROJECT_SOURCE_DIR}/common/model/table_model.cc
)
list(APPEND CTAB_RUNTIME_SOURCES ${CTAB_RUNTIME_MODEL_SOURCES})
set_source_files_properties(${CTAB_RUNTIME_MODEL_SOURCES} model_reader.cc exact_fallback.cc
  motion_advance.cc
  PROPERTIES COMPILE_OPTIONS "-fvisibility=hidden;-fvisibility-inlines-hidden")
# No fused multiply-add in the model, as in common/model/CMakeLists.txt.
set_property(SOURCE ${CTAB_RUNTIME_MODEL_SOURCES} APPEND PROPERTY COMPILE_OPTIONS -ffp-contract=off)
# The advancement's square roots as sqrtsd alone, without the call into
# libm that GCC keeps for a negative argument only to set errno: the same
# values (IEEE sqrt either way), nothing else changes.
set_property(SOURCE motion_advance.cc APPEND PROPERTY COMPILE_OPTIONS -fno-math-errno)

# One object library compiled once (PIC) for both the static and the shared
# library. ctab_common's objects are folded into both, so each is
# self-contained: a controller links libctab.a or libctab.so and the C++
# standard library, nothing else. In-tree targets that also link ctab_common
# get the same objects twice in two archives; the linker takes each once.
add_library(ctab_runtime_objects OBJECT ${CTAB_RUNTIME_SOURCES})
target_include_directories(ctab_runtime_objects PUBLIC
  ${PROJECT_SOURCE_DIR}/runtime/include ${PROJECT_SOURCE_DIR})
target_compile_features(ctab_runtime_objects PUBLIC cxx_std_20)
target_link_libraries(ctab_runtime_objects PRIVATE Eigen3::Eigen)  # headers only

set(CTAB_LIBRARY_OBJECTS
  $<TARGET_OBJECTS:ctab_runtime_objects> $<TARGET_OBJECTS:ctab_common>)
# In the tree the common headers come from the source root; installed, only
# the public headers (ctab/ctab.h, ctab/ctab.hpp) are there.
set(CTAB_LIBRARY_INCLUDES
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/runtime/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

add_library(ctab_runtime STATIC ${CTAB_LIBRARY_OBJECTS})
set_target_properties(ctab_runtime PROPERTIES OUTPUT_NAME ctab EXPORT_NAME ctab_static)
target_include_directories(ctab_runtime PUBLIC ${CTAB_LIBRARY_INCLUDES})
# libctab.a is C++: a project with the C++ compiler enabled links with it; a
# C-only project links with the C compiler, so name the C++ runtime for it.
target_link_libraries(ctab_runtime INTERFACE "$<$<LINK_LANGUAGE:C>:stdc++;m>")

add_library(ctab_runtime_shared SHARED ${CTAB_LIBRARY_OBJECTS})
set_target_properties(ctab_runtime_shared PROPERTIES OUTPUT_NAME ctab EXPORT_NAME ctab
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(ctab_runtime_shared PUBLIC ${CTAB_LIBRARY_INCLUDES})
