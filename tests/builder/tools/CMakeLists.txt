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
