add_executable(bench_daemon daemon_bench.cpp)
target_link_libraries(bench_daemon PRIVATE cellbench::options cellbench::daemon
                                           nlohmann_json::nlohmann_json benchmark::benchmark
                                           benchmark::benchmark_main)

# Harness programs (not ctest tests): the built cellbenchd as a child process, driven through its
# control socket (docs/performance.md). They reuse the test support library (DaemonProcess,
# RpcConnection), so they are built only with the tests.
if(TARGET cellbench::test_daemon)
  foreach(harness cell_load daemon_resources)
    add_executable(bench_${harness} ${harness}_bench.cpp)
    target_link_libraries(bench_${harness} PRIVATE cellbench::options cellbench::test_daemon
                                                   nlohmann_json::nlohmann_json CLI11::CLI11)
    target_compile_definitions(bench_${harness} PRIVATE
                               CELLBENCHD="$<TARGET_FILE:cellbenchd>"
                               CELLBENCH_SIM_JSON="${PROJECT_SOURCE_DIR}/config/sim.json")
    add_dependencies(bench_${harness} cellbenchd)
  endforeach()
  target_include_directories(bench_cell_load PRIVATE ${PROJECT_SOURCE_DIR}/bench/support)
  target_link_libraries(bench_cell_load PRIVATE cellbench::cell cellbench::sim_cell
                                                cellbench::sim_krc cellbench::sim_tracker)
endif()
