ctab_add_test(slice_cluster_test SOURCES slice_cluster_test.cc LIBS ctab_encode)
ctab_add_test(condense_test SOURCES condense_test.cc LIBS ctab_encode)
ctab_add_test(symmetry_test SOURCES symmetry_test.cc LIBS ctab_encode)
