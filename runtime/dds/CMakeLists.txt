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

add_library(ctab_dds STATIC
  dds_env.cc
  live_table.cc
  version_check.cc
  signed_tables.cc
  table_cache.cc
  realtime.cc
  client_limits.cc
  query_admission.cc
  server.cc
  serve_command.cc
  client.cc
  publisher.cc
)
# ctab_dds_types is an INTERFACE library carrying the generated .c as a
# source: link it PRIVATE so the type descriptors are compiled once, into
# ctab_dds, and export only the generated header's directory.
target_link_libraries(ctab_dds PUBLIC ctab_runtime ctab_common ctab_atomic_file ctab_trust CycloneDDS::ddsc
  PRIVATE ctab_dds_types)
target_include_directories(ctab_dds PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/runtime/include
  ${CMAKE_CURRENT_BINARY_DIR})
target_compile_features(ctab_dds PUBLIC cxx_std_20)

# Standalone server binary (also reachable as `ctab serve` once folded into
# runtime/tools' ctab).
add_executable(ctab-serve serve_main.cc)
target_link_libraries(ctab-serve PRIVATE ctab_dds)

# `ctab serve`: runtime/tools defines the ctab tool before this directory is
# processed; add the subcommand to it from here so ctab links DDS only when
# DDS is built.
if(TARGET ctab)
  target_sources(ctab PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/serve_cli.cc)
  target_link_libraries(ctab PRIVATE ctab_dds)
  target_compile_definitions(ctab PRIVATE CTAB_WITH_DDS_SERVE=1)
endif()
