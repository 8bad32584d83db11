# daemon/interlocks: the cell PLC as a daemon component (CellInterlocks): the interlock monitor
# over Modbus, the simulated PLC when sim.plc.enabled, status section `plc`, sim.plc.* methods.
find_package(spdlog REQUIRED)
cellbench_add_library(interlocks
  SOURCES src/cell_interlocks.cpp
  PUBLIC_DEPS cellbench::daemon
  PRIVATE_DEPS cellbench::modbus cellbench::sim_plc nlohmann_json::nlohmann_json spdlog::spdlog)
