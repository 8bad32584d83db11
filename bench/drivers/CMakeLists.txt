# Driver benchmarks (run from the release preset; figures in docs/tracker.md).
add_executable(bench_tracker_parse tracker_parse_bench.cpp)
target_link_libraries(bench_tracker_parse PRIVATE cellbench::options cellbench::tracker
                                                  benchmark::benchmark benchmark::benchmark_main)

add_executable(bench_tracker_link tracker_link_bench.cpp)
target_link_libraries(bench_tracker_link PRIVATE cellbench::options cellbench::tracker
                                                 cellbench::sim_tracker benchmark::benchmark
                                                 benchmark::benchmark_main)

add_executable(bench_rsi_latency rsi_latency_bench.cpp)
target_link_libraries(bench_rsi_latency PRIVATE cellbench::options cellbench::kuka cellbench::sim_krc
                                                benchmark::benchmark)
target_include_directories(bench_rsi_latency PRIVATE ${PROJECT_SOURCE_DIR}/bench/support)

add_executable(bench_sim_kinematics sim_kinematics_bench.cpp)
target_link_libraries(bench_sim_kinematics PRIVATE cellbench::options cellbench::sim_krc
                                                   benchmark::benchmark)
