find_package(GTest REQUIRED)
include(GoogleTest)

# ctab_add_test(NAME SOURCES a.cc b.cc LIBS lib1 lib2 [LABELS l])
function(ctab_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CTAB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()

# Python tests run on Debian's interpreter, which has the packages
# ci/install-deps installs (python3-jsonschema, python3-yaml); a python3
# found earlier on PATH may lack them.
find_program(CTAB_DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT CTAB_DEBIAN_PYTHON3)
  set(CTAB_DEBIAN_PYTHON3 python3)
endif()

# package/ installs this tree and builds examples/controller against it.
foreach(part common builder runtime dds interop integration repo package bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
