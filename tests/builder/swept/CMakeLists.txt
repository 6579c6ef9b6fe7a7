ctab_add_test(swept_bodies_test SOURCES swept_bodies_test.cc LIBS ctab_swept ctab_config)
ctab_add_test(core_bodies_test SOURCES core_bodies_test.cc LIBS ctab_swept ctab_config)
