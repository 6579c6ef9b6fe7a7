cmake_minimum_required(VERSION 3.25)
project(ctab VERSION 0.1.0 LANGUAGES C CXX)

# ctab: collision tables for packaging robots.
#   common/   shared by builder and runtime: primitives, the table format
#             (format/) and the exact model (model/)
#   builder/  one folder per stage: config, swept, sample, encode, shard,
#             distribute, report; tools/ is ctab-build
#   runtime/  libctab (src/), ctab (tools/), the DDS service (dds/) and the
#             simulated cell (sim/)
#   tests/    unit, property, integration tests and benchmarks

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CTAB_BUILD_TESTS "Build tests and benchmarks" ON)
option(CTAB_WITH_DDS "Build the Cyclone DDS service" ON)
option(CTAB_WITH_MPI "Build MPI support into ctab-build" ON)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Install layout (lib, include, bin); also the libraries' install interface.
include(GNUInstallDirs)

set(CTAB_VERSION_STRING "${PROJECT_VERSION}")

add_subdirectory(common)
add_subdirectory(runtime)
add_subdirectory(builder)
# ctab-sim loads YAML configs with the builder's loader: after the builder.
add_subdirectory(runtime/sim)
# cmake --install: libctab, headers, tools, the CMake package, ctab.pc; CPack.
add_subdirectory(package)
if(CTAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
