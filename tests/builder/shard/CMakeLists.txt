ctab_add_test(build_table_test SOURCES build_table_test.cc LIBS ctab_shard)
ctab_add_test(shard_file_test SOURCES shard_file_test.cc LIBS ctab_shard)
ctab_add_test(merge_test SOURCES merge_test.cc LIBS ctab_shard)
ctab_add_test(three_valued_test SOURCES three_valued_test.cc LIBS ctab_shard ctab_runtime)
