# The simulated cell PLC: a Modbus TCP server (libmodbus) whose inputs tests and the operator flip.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET libmodbus>=3.1)
find_package(Threads REQUIRED)

cellbench_add_library(sim_plc
  SOURCES src/sim_plc.cpp
  PUBLIC_DEPS Threads::Threads
  PRIVATE_DEPS PkgConfig::LIBMODBUS)
