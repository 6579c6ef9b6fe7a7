# What `cmake --install` puts under the prefix, in three components (also the
# three Debian packages of `cpack`):
#   runtime  libctab.so.<version> and its SONAME link
#   dev      the public headers, libctab.a, the libctab.so link, the CMake
#            package (find_package(ctab): ctab::ctab, ctab::ctab_static) and
#            ctab.pc for pkg-config
#   tools    ctab, ctab-build, ctab-sim and ctab-serve (the last two with DDS)
# and, with DDS, a fourth:
#   dds      the DDS client library for controllers: libctab_dds.a,
#            <ctab/ctab_dds_client.h> (C API) and its CMake targets
#            (find_package(ctab): ctab::dds), needing Cyclone DDS. Its own
#            export file, so find_package(ctab) without it still works.
include(CMakePackageConfigHelpers)

set(CTAB_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ctab)

install(TARGETS ctab_runtime_shared ctab_runtime EXPORT ctabTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT runtime NAMELINK_COMPONENT dev
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(FILES
  ${PROJECT_SOURCE_DIR}/runtime/include/ctab/ctab.h
  ${PROJECT_SOURCE_DIR}/runtime/include/ctab/ctab.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ctab COMPONENT dev)

if(TARGET ctab_dds_client)
  install(TARGETS ctab_dds_client EXPORT ctabDdsTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dds)
  install(FILES ${PROJECT_SOURCE_DIR}/runtime/dds/ctab_dds_client.h
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ctab COMPONENT dds)
  install(EXPORT ctabDdsTargets NAMESPACE ctab:: DESTINATION ${CTAB_CMAKE_DIR} COMPONENT dds)
endif()

foreach(tool ctab ctab-build ctab-sim ctab-serve)
  if(TARGET ${tool})
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
  endif()
endforeach()

# The CMake package: relocatable (paths relative to where it is installed).
install(EXPORT ctabTargets NAMESPACE ctab:: DESTINATION ${CTAB_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(ctabConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ctabConfig.cmake INSTALL_DESTINATION ${CTAB_CMAKE_DIR})
# Same major version as the SONAME (libctab.so.<major>).
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ctabConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES
  ${CMAKE_CURRENT_BINARY_DIR}/ctabConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/ctabConfigVersion.cmake
  DESTINATION ${CTAB_CMAKE_DIR} COMPONENT dev)

# ctab.pc names the prefix given at install time (cmake --install --prefix,
# or /usr in the Debian packages), not the one configured: the version and
# directories are filled in now, the prefix when installing.
set(CTAB_PC_PREFIX "@CTAB_PC_PREFIX@")
configure_file(ctab.pc.in ${CMAKE_CURRENT_BINARY_DIR}/ctab.pc.in @ONLY)
install(CODE "
  set(CTAB_PC_PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
  configure_file(\"${CMAKE_CURRENT_BINARY_DIR}/ctab.pc.in\"
                 \"${CMAKE_CURRENT_BINARY_DIR}/ctab.pc\" @ONLY)
" COMPONENT dev)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ctab.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)

# Debian packages: `cpack -G DEB` in the build directory gives libctab0,
# libctab-dev and ctab-tools.
set(CPACK_PACKAGE_NAME ctab)
set(CPACK_PACKAGE_VENDOR ctab)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Collision tables for packaging robots")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL runtime dev tools)
if(TARGET ctab_dds_client)
  list(APPEND CPACK_COMPONENTS_ALL dds)
endif()
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "ctab maintainers")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS ON)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME libctab${PROJECT_VERSION_MAJOR})
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SECTION libs)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME libctab-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME ctab-tools)
set(CPACK_DEBIAN_DDS_PACKAGE_NAME libctab-dds-dev)
set(CPACK_DEBIAN_DDS_PACKAGE_SECTION libdevel)
# A static library: no shlibdeps; it needs Cyclone's development files.
set(CPACK_DEBIAN_DDS_PACKAGE_DEPENDS cyclonedds-dev)
set(CPACK_COMPONENT_RUNTIME_DESCRIPTION "ctab runtime library (libctab.so)")
set(CPACK_COMPONENT_DEV_DESCRIPTION "ctab development files: headers, libctab.a, CMake package, ctab.pc")
set(CPACK_COMPONENT_TOOLS_DESCRIPTION "ctab tools: ctab, ctab-build, ctab-sim, ctab-serve")
set(CPACK_COMPONENT_DDS_DESCRIPTION "ctab DDS client library: libctab_dds.a, ctab_dds_client.h, ctab::dds")
set(CPACK_COMPONENT_DDS_DEPENDS dev)
set(CPACK_COMPONENT_DEV_DEPENDS runtime)
# The tools link libctab statically; their other libraries (yaml-cpp,
# OpenMP, Cyclone DDS, ...) become Depends through dpkg-shlibdeps.
find_program(CTAB_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(CTAB_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
endif()
include(CPack)
