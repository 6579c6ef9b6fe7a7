# Benchmarks (Google Benchmark): built by the default build, not run by ctest.
find_package(benchmark REQUIRED)

add_executable(cluster_bench cluster_bench.cc)
target_link_libraries(cluster_bench PRIVATE ctab_builder benchmark::benchmark)
target_compile_definitions(cluster_bench PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The exact check, ours vs FCL, and SAT alone vs fcl::OBB (tests/bench/exact_bench.cc).
find_package(fcl REQUIRED)
add_executable(exact_bench exact_bench.cc)
target_link_libraries(exact_bench PRIVATE ctab_model fcl benchmark::benchmark)
target_compile_definitions(exact_bench PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
