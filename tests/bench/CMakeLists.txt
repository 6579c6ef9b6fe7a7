# Benchmarks (Google Benchmark): built by the default build, not run by ctest.
find_package(benchmark REQUIRED)

add_executable(cluster_bench cluster_bench.cc)
target_link_libraries(cluster_bench PRIVATE ctab_shard benchmark::benchmark)
target_compile_definitions(cluster_bench PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Runtime query latency / throughput / motion, with the exact check in the
# same run (tests/bench/query_bench.cc says how to point it at tables).
add_executable(query_bench query_bench.cc)
target_link_libraries(query_bench PRIVATE ctab_runtime ctab_runtime_testlib ctab_swept ctab_model ctab_config
  benchmark::benchmark)
target_compile_definitions(query_bench PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CTAB_BINARY_DIR="${PROJECT_BINARY_DIR}")

# The exact check, ours vs FCL, and SAT alone vs fcl::OBB (tests/bench/exact_bench.cc).
find_package(fcl REQUIRED)
add_executable(exact_bench exact_bench.cc)
target_link_libraries(exact_bench PRIVATE ctab_swept ctab_config ctab_model fcl benchmark::benchmark)
target_compile_definitions(exact_bench PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# DDS round trip vs ddsperf, version delivery, hot swap under load
# (tests/bench/dds_bench.cc); only when the DDS service is built.
if(TARGET ctab_dds AND TARGET ctab_dds_test_tables)
  add_executable(dds_bench dds_bench.cc)
  target_link_libraries(dds_bench PRIVATE ctab_dds ctab_dds_test_tables benchmark::benchmark)
  target_compile_definitions(dds_bench PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CTAB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(dds_bench ctab-serve)
endif()

# A light 1 kHz DDS client for tests/bench/soak_bench.sh (SOAK_CLIENT=light).
if(TARGET ctab_dds AND TARGET ctab_config AND TARGET ctab_cli)
  add_executable(soak_client soak_client.cc)
  target_link_libraries(soak_client PRIVATE ctab_dds ctab_config ctab_cli)
endif()

# Sampler build throughput vs the brute-force reference, thread scaling and
# peak memory (tests/bench/build_bench.cc).
add_executable(build_bench build_bench.cc)
target_link_libraries(build_bench PRIVATE ctab_shard benchmark::benchmark)
target_compile_definitions(build_bench PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Signature checking: Ed25519 beyond the digest, BLAKE2b vs XXH64, a version
# check without and with trusted keys (tests/bench/trust_bench.cc).
if(TARGET ctab_dds AND TARGET ctab_dds_test_tables)
  add_executable(trust_bench trust_bench.cc)
  target_link_libraries(trust_bench PRIVATE ctab_dds ctab_trust ctab_dds_test_tables
    benchmark::benchmark)
endif()
