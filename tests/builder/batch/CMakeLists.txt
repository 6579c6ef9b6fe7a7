# The batch stage as a library: the manifest's validation, table keys, the
# catalogue's JSON (read back by a strict JSON reader of its own), the
# batch's progress shares and the verify report.
ctab_add_test(batch_manifest_test SOURCES manifest_test.cc LIBS ctab_batch)
ctab_add_test(batch_catalogue_test
  SOURCES catalogue_test.cc ${PROJECT_SOURCE_DIR}/tests/builder/config/json_reader.cc
  LIBS ctab_batch)
