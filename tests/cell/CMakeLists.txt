find_package(spdlog REQUIRED)

cellbench_add_test(cell_ports_test
  SOURCES cell_ports_test.cpp
  LIBS cellbench::cell cellbench::calib Eigen3::Eigen nlohmann_json::nlohmann_json
  TIMED_CELL)
target_compile_definitions(cell_ports_test PRIVATE
                           CELLBENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

cellbench_add_test(cell_devices_test
  SOURCES cell_devices_test.cpp
  LIBS cellbench::cell cellbench::calib Eigen3::Eigen nlohmann_json::nlohmann_json
       spdlog::spdlog)
target_compile_definitions(cell_devices_test PRIVATE
                           CELLBENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           CELLBENCHD="$<TARGET_FILE:cellbenchd>")
add_dependencies(cell_devices_test cellbenchd)
