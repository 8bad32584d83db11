# drivers/modbus: Modbus TCP/RTU master (libmodbus) and the interlock monitor of the cell PLC.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET libmodbus>=3.1)
find_package(Threads REQUIRED)

cellbench_add_library(modbus
  SOURCES src/modbus_client.cpp src/interlock_state.cpp src/interlock_monitor.cpp
  PUBLIC_DEPS Threads::Threads
  PRIVATE_DEPS PkgConfig::LIBMODBUS)
