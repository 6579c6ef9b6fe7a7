ctab_add_test(config_test SOURCES config_test.cc LIBS ctab_config)
ctab_add_test(bad_config_test SOURCES bad_config_test.cc LIBS ctab_config)
ctab_add_test(config_fuzz_test SOURCES config_fuzz_test.cc LIBS ctab_config)
ctab_add_test(reachability_test SOURCES reachability_test.cc LIBS ctab_config)
# The schema test walks YAML itself (against the JSON Schema), so it links yaml-cpp directly.
find_package(yaml-cpp REQUIRED)
ctab_add_test(schema_test SOURCES schema_test.cc json_reader.cc yaml_schema_check.cc LIBS ctab_config yaml-cpp)
# Ties config's tool limit to the model's body capacity (needs the model's headers).
if(TARGET ctab_model)
  ctab_add_test(tool_limit_test SOURCES tool_limit_test.cc LIBS ctab_config ctab_model)
endif()
