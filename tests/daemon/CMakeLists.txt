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
