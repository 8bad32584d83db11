add_executable(bench_rsi_latency rsi_latency_bench.cpp)
target_link_libraries(bench_rsi_latency PRIVATE cellbench::options cellbench::kuka cellbench::sim_krc
                                                benchmark::benchmark)
