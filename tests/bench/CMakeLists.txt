# Benchmarks (Google Benchmark): built by the default build, not run by ctest.
find_package(benchmark REQUIRED)

add_executable(cluster_bench cluster_bench.cc)
target_link_libraries(cluster_bench PRIVATE ctab_builder benchmark::benchmark)
target_compile_definitions(cluster_bench PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
