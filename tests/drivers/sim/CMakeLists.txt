cellbench_add_test(tracker_sim_link_test SOURCES tracker_sim_link_test.cpp
  LIBS cellbench::tracker cellbench::sim_tracker)
cellbench_add_test(tracker_sim_fault_test SOURCES tracker_sim_fault_test.cpp
  LIBS cellbench::tracker cellbench::sim_tracker)
cellbench_add_test(tracker_sim_device_test SOURCES tracker_sim_device_test.cpp
  LIBS cellbench::tracker cellbench::sim_tracker)
cellbench_add_test(tracker_probe_cli_test SOURCES tracker_probe_cli_test.cpp
  LIBS cellbench::tracker cellbench::sim_tracker nlohmann_json::nlohmann_json)
target_compile_definitions(tracker_probe_cli_test PRIVATE CELLBENCH_CLI="$<TARGET_FILE:cellbench>")
add_dependencies(tracker_probe_cli_test cellbench)
cellbench_add_test(tracker_sim_cli_test SOURCES tracker_sim_cli_test.cpp LIBS cellbench::tracker)
target_compile_definitions(tracker_sim_cli_test PRIVATE CELLBENCH_SIM="$<TARGET_FILE:cellbench-sim>")
add_dependencies(tracker_sim_cli_test cellbench-sim)

cellbench_add_test(sim_rsi_loopback_test
  SOURCES rsi_loopback_test.cpp
  LIBS cellbench::kuka cellbench::sim_krc)

cellbench_add_test(sim_kinematics_test
  SOURCES kinematics_test.cpp
  LIBS cellbench::sim_krc Eigen3::Eigen)

cellbench_add_test(sim_eki_motion_test
  SOURCES eki_motion_test.cpp
  LIBS cellbench::kuka cellbench::sim_krc)

cellbench_add_test(sim_cli_test
  SOURCES sim_cli_test.cpp
  LIBS cellbench::kuka)
target_compile_definitions(sim_cli_test PRIVATE CELLBENCH_SIM="$<TARGET_FILE:cellbench-sim>")
add_dependencies(sim_cli_test cellbench-sim)

cellbench_add_test(sim_cell_test
  SOURCES sim_cell_test.cpp
  LIBS cellbench::sim_cell cellbench::kuka cellbench::tracker cellbench::calib Eigen3::Eigen)
