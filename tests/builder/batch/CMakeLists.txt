# The batch stage as a library: the manifest's validation, table keys, the
# catalogue's JSON (read back by a strict JSON reader: nlohmann-json), the
# batch's progress shares and the verify report.
ctab_add_test(batch_manifest_test SOURCES manifest_test.cc LIBS ctab_batch)
find_package(nlohmann_json 3 REQUIRED)
ctab_add_test(batch_catalogue_test SOURCES catalogue_test.cc
  LIBS ctab_batch nlohmann_json::nlohmann_json)
# Real catalogues of `ctab-build batch` against schemas/catalogue.schema.json
# (Debian's python3-jsonschema).
if(TARGET ctab-build)
  add_test(NAME catalogue_schema_test
    COMMAND ${CTAB_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/catalogue_schema_test.py
      --ctab-build $<TARGET_FILE:ctab-build> --source ${PROJECT_SOURCE_DIR})
  set_tests_properties(catalogue_schema_test PROPERTIES TIMEOUT 600)
endif()
