# ctab_dds: the Cyclone DDS query service, client and table publisher.
# Not part of libctab (ctab_runtime): controllers that query in process
# never link DDS. Built only with CTAB_WITH_DDS and when Cyclone is found.
if(NOT CTAB_WITH_DDS)
  return()
endif()
find_package(CycloneDDS QUIET)
if(NOT CycloneDDS_FOUND)
  message(WARNING "CTAB_WITH_DDS: Cyclone DDS not found (cyclonedds-dev); DDS service not built")
  return()
endif()
if(NOT TARGET ctab_runtime)
  message(WARNING "CTAB_WITH_DDS: ctab_runtime not defined yet; DDS service not built")
  return()
endif()

# Types from schemas/ctab_dds.idl -> ctab_dds.c / ctab_dds.h in the binary dir.
idlc_generate(TARGET ctab_dds_types
  FILES ${PROJECT_SOURCE_DIR}/schemas/ctab_dds.idl
  WARNINGS no-implicit-extensibility)

# The client library for controllers, installed as ctab::dds
# (package/CMakeLists.txt): the C API <ctab/ctab_dds_client.h> over
# ctab::dds::Client, with dds_env's topic names and QoS and the generated
# type descriptors compiled in (ctab_dds_types is an INTERFACE library
# carrying the generated .c; taking the file as a source compiles it once,
# here, and keeps the exported target free of in-tree dependencies). It
# needs Cyclone only: of libctab it uses the header's codes, of ctab_common
# the inline parts of status.h.
add_library(ctab_dds_client STATIC
  dds_env.cc
  realtime.cc
  reply_ledger.cc
  matched_servers.cc
  client.cc
  ${CMAKE_CURRENT_BINARY_DIR}/ctab_dds.c
)
add_dependencies(ctab_dds_client ctab_dds_types_generate)
# Installed as libctab_dds.a; built in client/ as the in-tree ctab_dds
# (server side) has that name here.
set_target_properties(ctab_dds_client PROPERTIES OUTPUT_NAME ctab_dds EXPORT_NAME dds
  ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/client POSITION_INDEPENDENT_CODE ON)
target_link_libraries(ctab_dds_client PUBLIC CycloneDDS::ddsc)
# C programs linking the (C++) archive need the C++ standard library.
target_link_libraries(ctab_dds_client INTERFACE "$<$<LINK_LANGUAGE:C>:stdc++;m>")
target_include_directories(ctab_dds_client PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/runtime/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(ctab_dds_client PUBLIC cxx_std_20)

# Everything else: the server, the publisher and their checks.
add_library(ctab_dds STATIC
  live_table.cc
  version_check.cc
  signed_tables.cc
  table_cache.cc
  client_limits.cc
  query_admission.cc
  reply_router.cc
  qos_events.cc
  heap_trim.cc
  server.cc
  serve_command.cc
  publisher.cc
)
target_link_libraries(ctab_dds PUBLIC ctab_dds_client ctab_runtime ctab_common ctab_atomic_file ctab_trust
  CycloneDDS::ddsc PRIVATE ctab_cli)
target_include_directories(ctab_dds PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/runtime/include
  ${CMAKE_CURRENT_BINARY_DIR})
target_compile_features(ctab_dds PUBLIC cxx_std_20)

# Standalone server binary (also reachable as `ctab serve` once folded into
# runtime/tools' ctab).
add_executable(ctab-serve serve_main.cc)
target_link_libraries(ctab-serve PRIVATE ctab_dds)

# `ctab serve` and `ctab ask`: runtime/tools defines the ctab tool before
# this directory is processed; add the subcommands to it from here so ctab
# links DDS only when DDS is built.
if(TARGET ctab)
  target_sources(ctab PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/serve_cli.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/ask_command.cc)
  target_link_libraries(ctab PRIVATE ctab_dds ctab_cli)
  target_compile_definitions(ctab PRIVATE CTAB_WITH_DDS_SERVE=1)
endif()
