# daemon/orchestrator: the run orchestrator (RunDriver): calibration, validation and ISO 9283 runs
# over the daemon's RobotPort/TrackerPort, on its own worker thread.
find_package(spdlog REQUIRED)
find_package(Boost 1.74 REQUIRED)
cellbench_add_library(orchestrator
  SOURCES
    src/orchestrator_options.cpp
    src/run_orchestrator.cpp
    src/stream_math.cpp
  PUBLIC_DEPS cellbench::daemon cellbench::kuka nlohmann_json::nlohmann_json
  PRIVATE_DEPS cellbench::calib cellbench::iso9283 spdlog::spdlog Boost::headers)
# rpc_params.hpp: the daemon's checked access to JSON-RPC params (internal to daemon/).
target_include_directories(cellbench_orchestrator PRIVATE ${PROJECT_SOURCE_DIR}/daemon/src)
