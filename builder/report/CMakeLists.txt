# ctab_report: what `ctab-build report` measures of a table: how monotonic
# each pair's collision set is, the compressed size of its bitmap (liblzma
# and libzstd, in process), and its figures as PNG (libpng).
find_package(PkgConfig REQUIRED)
find_package(PNG REQUIRED)
pkg_check_modules(CTAB_LZMA REQUIRED IMPORTED_TARGET liblzma)
pkg_check_modules(CTAB_ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_library(ctab_report STATIC
  monotonicity.cc
  compressed_size.cc
  gray_png.cc
)
target_link_libraries(ctab_report PUBLIC ctab_format ctab_common
  PRIVATE PkgConfig::CTAB_LZMA PkgConfig::CTAB_ZSTD PNG::PNG)
