cellbench_add_test(sim_rsi_loopback_test
  SOURCES rsi_loopback_test.cpp
  LIBS cellbench::kuka cellbench::sim_krc)

cellbench_add_test(sim_kinematics_test
  SOURCES kinematics_test.cpp
  LIBS cellbench::sim_krc)

cellbench_add_test(sim_eki_motion_test
  SOURCES eki_motion_test.cpp
  LIBS cellbench::kuka cellbench::sim_krc)

cellbench_add_test(sim_cli_test
  SOURCES sim_cli_test.cpp
  LIBS cellbench::kuka)
target_compile_definitions(sim_cli_test PRIVATE CELLBENCH_SIM="$<TARGET_FILE:cellbench-sim>")
add_dependencies(sim_cli_test cellbench-sim)
