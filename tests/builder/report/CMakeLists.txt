ctab_add_test(monotonicity_test SOURCES monotonicity_test.cc LIBS ctab_report ctab_shard)
find_package(PNG REQUIRED)
ctab_add_test(gray_png_test SOURCES gray_png_test.cc LIBS ctab_report PNG::PNG)
