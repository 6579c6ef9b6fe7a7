ctab_add_test(config_test SOURCES config_test.cc LIBS ctab_config)
ctab_add_test(bad_config_test SOURCES bad_config_test.cc LIBS ctab_config)
ctab_add_test(config_fuzz_test SOURCES config_fuzz_test.cc LIBS ctab_config)
ctab_add_test(reachability_test SOURCES reachability_test.cc LIBS ctab_config)
