# drivers/sim: simulated cell devices behind real sockets (one library per device folder) and the
# cellbench-sim program. Each device registers one subcommand from its own <device>_command.cpp.
find_package(CLI11 REQUIRED)
add_subdirectory(tracker)
add_subdirectory(krc)
add_subdirectory(cell)
add_subdirectory(plc)

file(GLOB SIM_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
add_executable(cellbench-sim main.cpp ${SIM_COMMAND_SOURCES})
target_link_libraries(cellbench-sim PRIVATE cellbench::options cellbench::sim_tracker
                                            cellbench::sim_krc cellbench::sim_cell cellbench::sim_plc
                                            CLI11::CLI11)
install(TARGETS cellbench-sim RUNTIME DESTINATION bin)
