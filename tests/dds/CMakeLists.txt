# DDS service tests: only when ctab_dds is built (CTAB_WITH_DDS, Cyclone found).
if(NOT TARGET ctab_dds)
  return()
endif()
add_library(ctab_dds_test_tables STATIC test_tables.cc)
target_link_libraries(ctab_dds_test_tables PUBLIC ctab_format ctab_common GTest::gtest)
target_compile_definitions(ctab_dds_test_tables PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

ctab_add_test(dds_live_table_test SOURCES live_table_test.cc
  LIBS ctab_dds ctab_dds_test_tables LABELS dds)
ctab_add_test(dds_version_check_test SOURCES version_check_test.cc
  LIBS ctab_dds ctab_dds_test_tables LABELS dds)
ctab_add_test(dds_table_cache_test SOURCES table_cache_test.cc
  LIBS ctab_dds ctab_dds_test_tables LABELS dds)
ctab_add_test(dds_client_limits_test SOURCES client_limits_test.cc
  LIBS ctab_dds LABELS dds)
ctab_add_test(dds_heap_trim_test SOURCES heap_trim_test.cc
  LIBS ctab_dds LABELS dds)
ctab_add_test(dds_disagreement_test SOURCES disagreement_test.cc
  LIBS ctab_dds ctab_dds_test_tables LABELS dds)
ctab_add_test(dds_service_test SOURCES service_test.cc
  LIBS ctab_dds ctab_dds_test_tables LABELS dds)

# The simulated cell: needs ctab-sim's library and the sampler for a real table.
if(TARGET ctab_sim)
  ctab_add_test(dds_sim_test SOURCES sim_test.cc
    LIBS ctab_sim ctab_shard ctab_format ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_sim_test ctab-sim)
  ctab_add_test(dds_sim_four_robots_test SOURCES sim_four_robots_test.cc
    LIBS ctab_sim ctab_shard ctab_format LABELS dds)
endif()

# The tools as processes (ctab serve, ctab-build publish).
if(TARGET ctab AND TARGET ctab-build)
  ctab_add_test(dds_cli_test SOURCES cli_test.cc
    LIBS ctab_dds ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_cli_test ctab ctab-build)
endif()

# Deadlines and the safe state, against in-process servers and a killed
# `ctab serve` process.
if(TARGET ctab)
  ctab_add_test(dds_safe_state_test SOURCES safe_state_test.cc
    LIBS ctab_dds ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_safe_state_test ctab)
endif()

# A batch catalogue's table published to `ctab serve` (both as processes;
# ctab_build_test_util is defined in tests/integration whenever ctab-build is).
if(TARGET ctab AND TARGET ctab-build)
  ctab_add_test(dds_batch_publish_test SOURCES batch_publish_test.cc
    LIBS ctab_dds ctab_dds_test_tables ctab_batch ctab_build_test_util LABELS dds)
  add_dependencies(dds_batch_publish_test ctab ctab-build)
endif()

# Durable versions: read-only and full caches, damaged entries and stale
# temporary files reported on the status topic, and a `ctab serve` killed
# right after a swap restarts with that version.
if(TARGET ctab)
  ctab_add_test(dds_durable_cache_test SOURCES durable_cache_test.cc
    LIBS ctab_dds ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_durable_cache_test ctab)
endif()

# Redundant servers: one of two `ctab serve` killed under a 1 kHz loop.
if(TARGET ctab)
  ctab_add_test(dds_redundant_servers_test SOURCES redundant_servers_test.cc
    LIBS ctab_dds ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_redundant_servers_test ctab)
endif()

# Reply counts: sent, answered in time, late and lost, the ledger alone
# and against a `ctab serve` that answers, is stopped and is killed.
ctab_add_test(dds_reply_ledger_test SOURCES reply_ledger_test.cc LIBS ctab_dds LABELS dds)
if(TARGET ctab)
  ctab_add_test(dds_reply_counts_test SOURCES reply_counts_test.cc
    LIBS ctab_dds ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_reply_counts_test ctab)
endif()

# ci/chaos, short: a 1 kHz sim over two servers while versions are
# published every second and a seeded schedule kills servers and the
# publisher, corrupts cache entries and fills the cache (the 10-minute run
# is a benchmark, docs/benchmarks.md).
if(TARGET ctab AND TARGET ctab-build AND TARGET ctab-sim)
  add_test(NAME dds_chaos_short COMMAND ${PROJECT_SOURCE_DIR}/ci/chaos 25 1)
  set_tests_properties(dds_chaos_short PROPERTIES LABELS dds TIMEOUT 240
    ENVIRONMENT "BUILD_DIR=${PROJECT_BINARY_DIR};CHAOS_DIR=${CMAKE_CURRENT_BINARY_DIR}/chaos")
endif()

# A rogue participant for the security and flood tests (no credentials,
# another role's, or a flood of queries / client ids).
add_executable(dds_intruder dds_intruder.cc)
target_link_libraries(dds_intruder PRIVATE ctab_dds)

# DDS Security (configs/dds-secure.xml, ci/make-dds-pki) and the per-client
# limits, with `ctab serve` / `ctab-build publish` / dds_intruder processes.
if(TARGET ctab AND TARGET ctab-build)
  ctab_add_test(dds_security_test SOURCES security_test.cc
    LIBS ctab_dds ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_security_test ctab ctab-build dds_intruder)
endif()
if(TARGET ctab)
  ctab_add_test(dds_flood_test SOURCES flood_test.cc
    LIBS ctab_dds ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_flood_test ctab dds_intruder)
endif()

# Signed versions: CheckVersion with trusted keys, signed cache entries and
# --table files (signed_tables.h).
ctab_add_test(dds_signed_version_test SOURCES signed_version_test.cc
  LIBS ctab_dds ctab_dds_test_tables LABELS dds)

# `ctab serve --trust` as a process: each refusal on the status topic while
# the old table answers, a signed model change, key rotation, the cache.
if(TARGET ctab)
  ctab_add_test(dds_trust_service_test SOURCES trust_service_test.cc
    LIBS ctab_dds ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_trust_service_test ctab)
endif()

# The service answers as the exact model on a three-valued table (ctab-build
# build --cells three, ctab serve, compared with ExactChecker).
if(TARGET ctab AND TARGET ctab-build)
  ctab_add_test(dds_exact_service_test SOURCES exact_service_test.cc
    LIBS ctab_dds ctab_dds_test_tables ctab_swept ctab_model ctab_config LABELS dds)
  add_dependencies(dds_exact_service_test ctab ctab-build)
endif()

# Real-time mode (ctab serve --realtime, ClientOptions::realtime): SCHED_FIFO,
# mlockall, affinity, Cyclone's threads, and the refusals.
ctab_add_test(dds_realtime_test SOURCES realtime_test.cc LIBS ctab_dds ctab_dds_test_tables
  LABELS dds)
target_compile_definitions(dds_realtime_test PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Replies are volatile: a late reader gets no earlier replies, a restarted
# client takes only its own.
ctab_add_test(dds_reply_isolation_test SOURCES reply_isolation_test.cc
  LIBS ctab_dds ctab_dds_test_tables LABELS dds)
# A late copy of a reply (a routed writer's backlog, a second server's)
# never counts for the query now in its ring slot.
ctab_add_test(dds_late_copy_test SOURCES late_copy_test.cc
  LIBS ctab_dds ctab_dds_test_tables LABELS dds)
# Routed replies: a routed client's replies reach it alone (after the
# overlap), legacy clients and clients beyond the bound get broadcast ones.
ctab_add_test(dds_routed_replies_test SOURCES routed_replies_test.cc
  LIBS ctab_dds ctab_dds_test_tables LABELS dds)
if(TARGET ctab)
  add_dependencies(dds_routed_replies_test ctab)
endif()

# ctab serve logs peers of incompatible QoS; ctab ask answers as ctab query.
if(TARGET ctab)
  ctab_add_test(dds_qos_log_test SOURCES qos_log_test.cc
    LIBS ctab_dds ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_qos_log_test ctab)
  ctab_add_test(dds_ask_cli_test SOURCES ask_cli_test.cc
    LIBS ctab_dds_test_tables LABELS dds)
  add_dependencies(dds_ask_cli_test ctab)
endif()
