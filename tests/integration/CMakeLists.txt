# cellbenchd as a program on configs made from config/sim.json, in temporary state directories,
# driven only through its control socket (docs/testing.md).
set(INTEGRATION_DEFS CELLBENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                     CELLBENCHD="$<TARGET_FILE:cellbenchd>")

# The control API and the daemon's lifecycle: bad requests, bad configs, crashes.
cellbench_add_test(integration_api_test
  SOURCES bad_requests_test.cpp config_errors_test.cpp crash_recovery_test.cpp
  LIBS cellbench::test_daemon)
target_compile_definitions(integration_api_test PRIVATE ${INTEGRATION_DEFS})
add_dependencies(integration_api_test cellbenchd)

# End to end on the simulated cell: calibration, pose test and link loss against sim.truth.
cellbench_add_test(integration_cell_test
  SOURCES calibration_truth_test.cpp pose_truth_test.cpp link_loss_test.cpp interlock_test.cpp
  LIBS cellbench::test_daemon
  TIMED_CELL)
target_compile_definitions(integration_cell_test PRIVATE ${INTEGRATION_DEFS})
add_dependencies(integration_cell_test cellbenchd)

# Fault injection on the simulated cell: corrupted tracker replies, RSI stopped, EKI dropped
# mid-move, the database full (docs/testing.md, "Fault-injection suite").
cellbench_add_test(integration_fault_test
  SOURCES fault_injection_test.cpp
  LIBS cellbench::test_daemon
  TIMED_CELL)
target_compile_definitions(integration_fault_test PRIVATE ${INTEGRATION_DEFS})
add_dependencies(integration_fault_test cellbenchd)
