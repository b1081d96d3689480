# Google Benchmark suite (Debian's libbenchmark-dev). Speed figures go here, never in tests.
find_package(benchmark REQUIRED)

add_executable(bench_twin bench_twin.cpp)
target_link_libraries(bench_twin PRIVATE fibertwin_twin fibertwin_flags benchmark::benchmark)
