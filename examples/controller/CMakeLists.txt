# The example controllers built against an installed ctab:
#   cmake -S examples/controller -B build-controller -DCMAKE_PREFIX_PATH=PREFIX
#   cmake --build build-controller
# -DCTAB_STATIC=ON links libctab.a (ctab::ctab_static) instead of libctab.so.
# controller-dds (a client of `ctab serve`) is built when the DDS client
# library is installed (ctab::dds).
cmake_minimum_required(VERSION 3.16)
project(ctab_controller LANGUAGES C CXX)

find_package(ctab 0.1 REQUIRED)
option(CTAB_STATIC "Link libctab.a instead of libctab.so" OFF)
if(CTAB_STATIC)
  set(ctab_lib ctab::ctab_static)
else()
  set(ctab_lib ctab::ctab)
endif()

add_executable(controller-c main.c)
set_target_properties(controller-c PROPERTIES C_STANDARD 99)
target_link_libraries(controller-c PRIVATE ${ctab_lib})

add_executable(controller-cpp main.cpp)
set_target_properties(controller-cpp PROPERTIES CXX_STANDARD 20)
target_link_libraries(controller-cpp PRIVATE ${ctab_lib})

if(TARGET ctab::dds)
  add_executable(controller-dds dds_main.c)
  set_target_properties(controller-dds PROPERTIES C_STANDARD 99)
  target_link_libraries(controller-dds PRIVATE ctab::dds)
endif()
