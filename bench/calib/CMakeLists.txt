add_executable(bench_registration registration_bench.cpp)
target_link_libraries(bench_registration PRIVATE cellbench::options cellbench::calib benchmark::benchmark
                                                 benchmark::benchmark_main)
