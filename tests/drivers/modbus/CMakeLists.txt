cellbench_add_test(modbus_interlock_state_test
  SOURCES interlock_state_test.cpp
  LIBS cellbench::modbus)

cellbench_add_test(modbus_interlock_sim_test
  SOURCES interlock_sim_test.cpp
  LIBS cellbench::modbus cellbench::sim_plc)

cellbench_add_test(modbus_sim_plc_cli_test
  SOURCES sim_plc_cli_test.cpp
  LIBS cellbench::modbus)
target_compile_definitions(modbus_sim_plc_cli_test PRIVATE CELLBENCH_SIM="$<TARGET_FILE:cellbench-sim>")
add_dependencies(modbus_sim_plc_cli_test cellbench-sim)
