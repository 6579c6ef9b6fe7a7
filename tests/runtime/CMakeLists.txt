# Runtime tests: tables come from synthetic truths (synthetic_table.*) through
# the real writer, so they run without the builder.
add_library(ctab_runtime_testlib STATIC synthetic_table.cc)
target_link_libraries(ctab_runtime_testlib PUBLIC ctab_common ctab_table_writer ctab_runtime)
target_include_directories(ctab_runtime_testlib PUBLIC ${PROJECT_SOURCE_DIR})

ctab_add_test(ctab_runtime_query_test
  SOURCES query_test.cc
  LIBS ctab_runtime_testlib)

ctab_add_test(ctab_runtime_corruption_test
  SOURCES corruption_test.cc
  LIBS ctab_runtime_testlib)
