# The batch stage as a library: the manifest's validation, table keys, the
# catalogue's JSON (read back by a strict JSON reader: nlohmann-json), the
# batch's progress shares and the verify report.
ctab_add_test(batch_manifest_test SOURCES manifest_test.cc LIBS ctab_batch)
find_package(nlohmann_json 3 REQUIRED)
ctab_add_test(batch_catalogue_test SOURCES catalogue_test.cc
  LIBS ctab_batch nlohmann_json::nlohmann_json)
