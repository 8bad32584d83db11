add_executable(bench_daemon daemon_bench.cpp)
target_link_libraries(bench_daemon PRIVATE cellbench::options cellbench::daemon
                                           nlohmann_json::nlohmann_json benchmark::benchmark
                                           benchmark::benchmark_main)
