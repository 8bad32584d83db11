find_package(spdlog REQUIRED)
cellbench_add_test(orchestrator_run_orchestrator_test
  SOURCES run_orchestrator_test.cpp fake_cell.cpp
  LIBS cellbench::orchestrator cellbench::daemon cellbench::calib cellbench::kuka
       nlohmann_json::nlohmann_json spdlog::spdlog Eigen3::Eigen)
target_compile_definitions(orchestrator_run_orchestrator_test PRIVATE
                           CELLBENCH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
