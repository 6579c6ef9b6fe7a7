# The ctab-build binary as a process: `exact` and `report`.
ctab_add_test(exact_cli_test SOURCES exact_cli_test.cc LIBS ctab_swept ctab_config)
add_dependencies(exact_cli_test ctab-build)
ctab_add_test(report_test SOURCES report_test.cc LIBS ctab_report ctab_shard)
add_dependencies(report_test ctab-build)
