ctab_add_test(slice_cluster_test SOURCES slice_cluster_test.cc LIBS ctab_builder)
ctab_add_test(condense_test SOURCES condense_test.cc LIBS ctab_builder)
ctab_add_test(sampler_test SOURCES sampler_test.cc LIBS ctab_builder)
ctab_add_test(symmetry_test SOURCES symmetry_test.cc LIBS ctab_builder)
