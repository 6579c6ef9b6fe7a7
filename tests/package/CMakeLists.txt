# The installed package: cmake --install of this tree into a temporary
# prefix, examples/controller built against it (CMake and pkg-config, shared
# and static) and run. Needs the installed binaries built (the default target).
add_test(NAME ctab_package_install_test
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh
          ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}
          ${CMAKE_C_COMPILER} ${CMAKE_CXX_COMPILER})
set_tests_properties(ctab_package_install_test PROPERTIES TIMEOUT 300 LABELS package)

# The Debian packages (cpack -G DEB): each component's file list.
find_program(CTAB_DPKG_DEB dpkg-deb)
if(CTAB_DPKG_DEB)
  add_test(NAME ctab_package_deb_test
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(ctab_package_deb_test PROPERTIES TIMEOUT 300 LABELS package)
endif()
