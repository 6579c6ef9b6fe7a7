# ctab_report: what `ctab-build report` measures of a table: how monotonic
# each pair's collision set is, and the compressed size of its bitmap.
add_library(ctab_report STATIC monotonicity.cc)
target_link_libraries(ctab_report PUBLIC ctab_format ctab_common)
