add_executable(bench_registration registration_bench.cpp)
target_link_libraries(bench_registration PRIVATE cellbench::options cellbench::calib benchmark::benchmark
                                                 benchmark::benchmark_main)

foreach(b online_registration joint_calibration)
  string(REPLACE "_registration" "" short ${b})
  string(REPLACE "_calibration" "" short ${short})
  add_executable(bench_${b} ${short}_bench.cpp)
  target_link_libraries(bench_${b} PRIVATE cellbench::options cellbench::calib
                                           benchmark::benchmark benchmark::benchmark_main)
endforeach()
