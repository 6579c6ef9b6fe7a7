# Third-party DDS clients of `ctab serve`: a plain C Cyclone DDS client and
# a Fast DDS client, each generated from a copy of schemas/ctab_dds.idl (as
# someone outside the project would: no project header, no project library)
# and checked answer by answer against `ctab query` (interop_test.py).
# Each client is skipped, with a message, only when its tools are missing;
# ci/install-deps installs them.
if(NOT TARGET ctab_dds OR NOT TARGET ctab)
  return()
endif()

set(INTEROP_TABLE ${PROJECT_SOURCE_DIR}/tests/runtime/golden/v3_three_delta_line_booms_4d.ctab)
set(INTEROP_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/interop_test.py)
# The server's configuration, and the shipped client configurations a
# third party would start from.
set(INTEROP_CONFIG ${PROJECT_SOURCE_DIR}/configs/dds-loopback.xml)
set(INTEROP_CYCLONE_CLIENT_CONFIG ${PROJECT_SOURCE_DIR}/configs/dds-client-cyclone.xml)
set(INTEROP_FASTDDS_PROFILE ${PROJECT_SOURCE_DIR}/configs/fastdds-client-loopback.xml)

# ctab_interop_idl(DIR): copies the IDL into DIR at build time (the clients
# see only this copy) and sets INTEROP_IDL to it.
function(ctab_interop_idl dir)
  set(copy ${dir}/ctab_dds.idl)
  add_custom_command(OUTPUT ${copy}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
    COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/schemas/ctab_dds.idl ${copy}
    DEPENDS ${PROJECT_SOURCE_DIR}/schemas/ctab_dds.idl
    COMMENT "Copying ctab_dds.idl for a third-party client")
  set(INTEROP_IDL ${copy} PARENT_SCOPE)
endfunction()

# The Cyclone DDS C client: idlc (cyclonedds-tools) on the copy.
find_package(CycloneDDS QUIET)
find_program(IDLC_EXECUTABLE idlc)
if(IDLC_EXECUTABLE AND TARGET CycloneDDS::ddsc)
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/cyclone_gen)
  ctab_interop_idl(${gen})
  add_custom_command(OUTPUT ${gen}/ctab_dds.c ${gen}/ctab_dds.h
    COMMAND ${IDLC_EXECUTABLE} -Wno-implicit-extensibility ctab_dds.idl
    WORKING_DIRECTORY ${gen}
    DEPENDS ${INTEROP_IDL}
    COMMENT "idlc ctab_dds.idl (third-party Cyclone client)")
  add_executable(interop_cyclone_client cyclone_client.c ${gen}/ctab_dds.c)
  set_target_properties(interop_cyclone_client PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
  # Only the generated directory: no project include path.
  set_target_properties(interop_cyclone_client PROPERTIES INCLUDE_DIRECTORIES ${gen})
  target_link_libraries(interop_cyclone_client PRIVATE CycloneDDS::ddsc)
  add_test(NAME interop_cyclone_c
    COMMAND ${CTAB_DEBIAN_PYTHON3} ${INTEROP_DRIVER} --client $<TARGET_FILE:interop_cyclone_client>
      --ctab $<TARGET_FILE:ctab> --table ${INTEROP_TABLE} --config ${INTEROP_CONFIG}
      --client-config ${INTEROP_CYCLONE_CLIENT_CONFIG} --tag --status)
  set_tests_properties(interop_cyclone_c PROPERTIES LABELS "dds;interop" TIMEOUT 240)
else()
  message(STATUS "tests/interop: idlc not found (cyclonedds-tools); Cyclone C client skipped")
endif()

# The Fast DDS client: fastddsgen on the copy, libfastrtps (2.9) and fastcdr.
find_program(FASTDDSGEN_EXECUTABLE fastddsgen)
find_package(fastrtps QUIET)
find_package(fastcdr QUIET)
if(FASTDDSGEN_EXECUTABLE AND fastrtps_FOUND AND fastcdr_FOUND)
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/fastdds_gen)
  ctab_interop_idl(${gen})
  set(fastdds_sources ${gen}/ctab_dds.cxx ${gen}/ctab_ddsPubSubTypes.cxx)
  add_custom_command(OUTPUT ${fastdds_sources} ${gen}/ctab_dds.h ${gen}/ctab_ddsPubSubTypes.h
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace -d ${gen} ctab_dds.idl
    # Two defects of fastddsgen 2.3 (unqualified constants that do not
    # compile; arrays of bounded strings never deserialized), repaired in
    # the generated code only: fastddsgen_fix.py says what and why.
    COMMAND ${CTAB_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/fastddsgen_fix.py
      ${gen}/ctab_dds.cxx ctab_dds.h ctab::dds
    WORKING_DIRECTORY ${gen}
    DEPENDS ${INTEROP_IDL} ${CMAKE_CURRENT_SOURCE_DIR}/fastddsgen_fix.py
    COMMENT "fastddsgen ctab_dds.idl (third-party Fast DDS client)"
    VERBATIM)
  add_executable(interop_fastdds_client fastdds_client.cc ${fastdds_sources})
  set_target_properties(interop_fastdds_client PROPERTIES INCLUDE_DIRECTORIES ${gen})
  # Generated code, not ours: its warnings are not this project's.
  set_source_files_properties(${fastdds_sources} PROPERTIES COMPILE_OPTIONS "-w")
  target_link_libraries(interop_fastdds_client PRIVATE fastrtps fastcdr)
  add_test(NAME interop_fastdds
    COMMAND ${CTAB_DEBIAN_PYTHON3} ${INTEROP_DRIVER} --client $<TARGET_FILE:interop_fastdds_client>
      --ctab $<TARGET_FILE:ctab> --table ${INTEROP_TABLE} --config ${INTEROP_CONFIG}
      --fastdds-profile ${INTEROP_FASTDDS_PROFILE} --status)
  set_tests_properties(interop_fastdds PROPERTIES LABELS "dds;interop" TIMEOUT 240)
else()
  message(STATUS "tests/interop: fastddsgen or Fast DDS (libfastrtps-dev) not found; "
                 "Fast DDS client skipped")
endif()
