ctab_add_test(build_table_test SOURCES build_table_test.cc LIBS ctab_shard)
ctab_add_test(shard_file_test SOURCES shard_file_test.cc LIBS ctab_shard)
ctab_add_test(merge_test SOURCES merge_test.cc LIBS ctab_shard)
ctab_add_test(three_valued_test SOURCES three_valued_test.cc LIBS ctab_shard ctab_runtime)
ctab_add_test(three_valued_golden_test SOURCES three_valued_golden_test.cc LIBS ctab_shard ctab_runtime)
# Motions on three-valued tables of every shipped config against a
# fine-step exact reference (SplitMix from the runtime's test library).
ctab_add_test(motion_exact_test SOURCES motion_exact_test.cc
  LIBS ctab_shard ctab_runtime_testlib)
# Conservative advancement: its body speed bounds against the bodies' real
# motion, and its gap search's early stop against the full search.
ctab_add_test(motion_advance_test SOURCES motion_advance_test.cc
  LIBS ctab_shard ctab_runtime_testlib)
# The batch's grouped boundary queries against single queries and the exact
# model on three-valued tables of every shipped config.
ctab_add_test(batch_exact_test SOURCES batch_exact_test.cc LIBS ctab_shard ctab_runtime)
