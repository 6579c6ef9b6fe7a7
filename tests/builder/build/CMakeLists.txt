ctab_add_test(slice_cluster_test SOURCES slice_cluster_test.cc LIBS ctab_builder)
ctab_add_test(condense_test SOURCES condense_test.cc LIBS ctab_builder)
ctab_add_test(sampler_test SOURCES sampler_test.cc LIBS ctab_builder)
ctab_add_test(fast_sat_test SOURCES fast_sat_test.cc LIBS ctab_builder)
ctab_add_test(symmetry_test SOURCES symmetry_test.cc LIBS ctab_builder)
ctab_add_test(build_table_test SOURCES build_table_test.cc LIBS ctab_builder ctab_table_writer)
ctab_add_test(monotonicity_test SOURCES monotonicity_test.cc LIBS ctab_builder)
ctab_add_test(report_test SOURCES report_test.cc LIBS ctab_builder)
add_dependencies(report_test ctab-build)  # runs the ctab-build binary
