find_package(SQLite3 REQUIRED)

cellbench_add_test(daemon_run_state_machine_test
  SOURCES run_state_machine_test.cpp
  LIBS cellbench::daemon)

cellbench_add_test(daemon_config_loader_test
  SOURCES config_loader_test.cpp
  LIBS cellbench::daemon nlohmann_json::nlohmann_json)
target_compile_definitions(daemon_config_loader_test PRIVATE
                           CELLBENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

add_executable(storage_kill_helper storage_kill_helper.cpp)
target_link_libraries(storage_kill_helper PRIVATE cellbench::options cellbench::daemon)

cellbench_add_test(daemon_storage_test
  SOURCES storage_test.cpp
  LIBS cellbench::daemon SQLite::SQLite3)
target_compile_definitions(daemon_storage_test PRIVATE
                           STORAGE_KILL_HELPER="$<TARGET_FILE:storage_kill_helper>")
add_dependencies(daemon_storage_test storage_kill_helper)

find_package(spdlog REQUIRED)
cellbench_add_test(daemon_control_api_test
  SOURCES control_api_test.cpp
  LIBS cellbench::daemon nlohmann_json::nlohmann_json spdlog::spdlog)
target_compile_definitions(daemon_control_api_test PRIVATE
                           CELLBENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

cellbench_add_test(daemon_cellbenchd_process_test
  SOURCES cellbenchd_process_test.cpp
  LIBS cellbench::daemon cellbench::test_daemon nlohmann_json::nlohmann_json)
target_compile_definitions(daemon_cellbenchd_process_test PRIVATE
                           CELLBENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           CELLBENCHD="$<TARGET_FILE:cellbenchd>"
                           CELLBENCH_CLI="$<TARGET_FILE:cellbench>")
add_dependencies(daemon_cellbenchd_process_test cellbenchd cellbench)

cellbench_add_test(daemon_line_framer_test
  SOURCES line_framer_test.cpp
  LIBS cellbench::daemon)

cellbench_add_test(daemon_json_rpc_dispatcher_test
  SOURCES json_rpc_dispatcher_test.cpp
  LIBS cellbench::daemon nlohmann_json::nlohmann_json)

cellbench_add_test(daemon_run_manager_test
  SOURCES run_manager_test.cpp
  LIBS cellbench::daemon SQLite::SQLite3)

cellbench_add_test(daemon_cell_interlocks_test
  SOURCES cell_interlocks_test.cpp
  LIBS cellbench::interlocks cellbench::daemon cellbench::sim_plc nlohmann_json::nlohmann_json
       spdlog::spdlog)
target_compile_definitions(daemon_cell_interlocks_test PRIVATE
                           CELLBENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

cellbench_add_test(daemon_systemd_notify_test
  SOURCES systemd_notify_test.cpp
  LIBS cellbench::daemon nlohmann_json::nlohmann_json)
target_compile_definitions(daemon_systemd_notify_test PRIVATE
                           CELLBENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           CELLBENCHD="$<TARGET_FILE:cellbenchd>")
add_dependencies(daemon_systemd_notify_test cellbenchd)
# Measurement components (synthetic, seeded data; synthetic_measurements.hpp).
foreach(unit cell_calibration calibration_solver validation_report online_calibration_monitor
        path_metrics latency_estimator)
  cellbench_add_test(daemon_${unit}_test
    SOURCES ${unit}_test.cpp
    LIBS cellbench::daemon cellbench::calib nlohmann_json::nlohmann_json)
endforeach()
