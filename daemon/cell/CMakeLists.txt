# daemon/cell: the device layer of cellbenchd (robot and tracker ports over the drivers, the
# in-process simulated cell, recording of raw samples).
find_package(Threads REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

cellbench_add_library(cell
  SOURCES src/rsi_robot_port.cpp src/ndi_tracker_port.cpp src/sim_cell_host.cpp
          src/cell_devices.cpp
  PUBLIC_DEPS cellbench::daemon cellbench::kuka cellbench::tracker cellbench::sim_cell
              nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS cellbench::calib Eigen3::Eigen spdlog::spdlog)
