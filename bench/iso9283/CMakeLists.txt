add_executable(bench_iso9283_path path_analysis_bench.cpp)
target_link_libraries(bench_iso9283_path PRIVATE cellbench::options cellbench::iso9283 benchmark::benchmark
                                                 benchmark::benchmark_main)
