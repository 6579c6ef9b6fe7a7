ctab_add_test(config_test SOURCES config_test.cc LIBS ctab_config)
ctab_add_test(bad_config_test SOURCES bad_config_test.cc LIBS ctab_config)
ctab_add_test(config_fuzz_test SOURCES config_fuzz_test.cc LIBS ctab_config)
ctab_add_test(reachability_test SOURCES reachability_test.cc LIBS ctab_config)
# schemas/cell.schema.json against the loader: the schema side is Debian's
# python3-jsonschema (with python3-yaml), the loader side config_probe.
add_executable(config_probe config_probe.cc)
target_link_libraries(config_probe PRIVATE ctab_config)
add_test(NAME schema_test
  COMMAND ${CTAB_DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/schema_test.py
    --probe $<TARGET_FILE:config_probe> --source ${PROJECT_SOURCE_DIR})
set_tests_properties(schema_test PROPERTIES TIMEOUT 300)
# Ties config's tool limit to the model's body capacity (needs the model's headers).
if(TARGET ctab_model)
  ctab_add_test(tool_limit_test SOURCES tool_limit_test.cc LIBS ctab_config ctab_model)
endif()
