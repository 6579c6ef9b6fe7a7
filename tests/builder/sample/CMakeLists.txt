ctab_add_test(sampler_test SOURCES sampler_test.cc LIBS ctab_shard ctab_encode ctab_sample)
ctab_add_test(fast_sat_test SOURCES fast_sat_test.cc LIBS ctab_sample)
ctab_add_test(robot_cells_file_test SOURCES robot_cells_file_test.cc LIBS ctab_shard ctab_sample)
ctab_add_test(cell_bounds_test SOURCES cell_bounds_test.cc LIBS ctab_swept ctab_sample)
