cellbench_add_test(cli_csv_table_test
  SOURCES csv_table_test.cpp
  LIBS cellbench::cli)

cellbench_add_test(cli_calib_base_test
  SOURCES calib_base_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_calib_base_test PRIVATE CELLBENCH_CLI="$<TARGET_FILE:cellbench>")
add_dependencies(cli_calib_base_test cellbench)

cellbench_add_test(cli_iso9283_test
  SOURCES iso9283_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_iso9283_test PRIVATE CELLBENCH_CLI="$<TARGET_FILE:cellbench>")
add_dependencies(cli_iso9283_test cellbench)
cellbench_add_test(cli_calib_tool_joint_test
  SOURCES calib_tool_joint_cli_test.cpp
  LIBS cellbench::calib nlohmann_json::nlohmann_json)
target_compile_definitions(cli_calib_tool_joint_test PRIVATE CELLBENCH_CLI="$<TARGET_FILE:cellbench>")
add_dependencies(cli_calib_tool_joint_test cellbench)

cellbench_add_test(cli_rsi_listen_test
  SOURCES rsi_listen_cli_test.cpp
  LIBS cellbench::sim_krc nlohmann_json::nlohmann_json)
target_compile_definitions(cli_rsi_listen_test PRIVATE CELLBENCH_CLI="$<TARGET_FILE:cellbench>")
add_dependencies(cli_rsi_listen_test cellbench)

# Commands that talk to cellbenchd: results/export against a real daemon on a prefilled state
# directory, test/calibrate/progress against a scripted JSON-RPC server.
cellbench_add_test(cli_daemon_runs_test
  SOURCES daemon_runs_cli_test.cpp
  LIBS cellbench::daemon nlohmann_json::nlohmann_json)
target_compile_definitions(cli_daemon_runs_test PRIVATE CELLBENCH_CLI="$<TARGET_FILE:cellbench>"
                                                        CELLBENCHD="$<TARGET_FILE:cellbenchd>")
add_dependencies(cli_daemon_runs_test cellbench cellbenchd)

cellbench_add_test(cli_run_progress_test
  SOURCES run_progress_cli_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_run_progress_test PRIVATE CELLBENCH_CLI="$<TARGET_FILE:cellbench>")
add_dependencies(cli_run_progress_test cellbench)

cellbench_add_test(cli_progress_display_test
  SOURCES progress_display_test.cpp
  LIBS cellbench::cli nlohmann_json::nlohmann_json)

# `cellbench report` end to end on the simulated cell (cellbenchd at sim.time_scale 5), with the page
# rendered in headless Chromium (Debian chromium; skipped without it unless CI=true).
cellbench_add_test(cli_report_test
  SOURCES report_cli_test.cpp
  LIBS cellbench::test_daemon
  TIMED_CELL)
target_compile_definitions(cli_report_test PRIVATE CELLBENCH_CLI="$<TARGET_FILE:cellbench>"
                                                   CELLBENCHD="$<TARGET_FILE:cellbenchd>"
                                                   CELLBENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
add_dependencies(cli_report_test cellbench cellbenchd)
cellbench_regex_sources(report_cli_test.cpp)
