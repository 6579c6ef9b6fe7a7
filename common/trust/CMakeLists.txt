# ctab_trust: Ed25519 signatures of table versions (keys, trusted key sets,
# the signed statement, detached signature files), with libsodium. Not part
# of libctab, which links only the C++ standard library: ctab serve, ctab
# info and ctab-build link this, and so can a controller that wants to check
# a table's signature itself.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM IMPORTED_TARGET libsodium)
if(NOT SODIUM_FOUND)
  message(FATAL_ERROR "libsodium not found: install libsodium-dev (ci/install-deps)")
endif()

add_library(ctab_trust STATIC
  hex.cc
  field_lines.cc
  sodium_init.cc
  keys.cc
  trusted_keys.cc
  statement.cc
  signature_file.cc
  sign_verify.cc
)
target_link_libraries(ctab_trust PUBLIC ctab_common PRIVATE PkgConfig::SODIUM)
target_include_directories(ctab_trust PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(ctab_trust PUBLIC cxx_std_20)
