# The ctab-build binary as a process: `exact`, `report` and `verify`.
ctab_add_test(exact_cli_test SOURCES exact_cli_test.cc LIBS ctab_swept ctab_config)
add_dependencies(exact_cli_test ctab-build)
ctab_add_test(report_test SOURCES report_test.cc LIBS ctab_report ctab_shard)
add_dependencies(report_test ctab-build)
ctab_add_test(verify_cli_test SOURCES verify_cli_test.cc LIBS ctab_shard ctab_config ctab_format)
add_dependencies(verify_cli_test ctab-build)
# keygen, sign and `ctab info --trust`.
ctab_add_test(trust_cli_test SOURCES trust_cli_test.cc LIBS ctab_common)
add_dependencies(trust_cli_test ctab-build ctab)
# Every ctab-build command line: help, errors, ranges, --flag=value.
ctab_add_test(build_cli_test SOURCES build_cli_test.cc LIBS ctab_common)
add_dependencies(build_cli_test ctab-build)
target_compile_definitions(build_cli_test PRIVATE CTAB_VERSION_STRING="${CTAB_VERSION_STRING}")
if(TARGET ctab_dds)
  target_compile_definitions(build_cli_test PRIVATE CTAB_TEST_WITH_PUBLISH=1)
endif()
