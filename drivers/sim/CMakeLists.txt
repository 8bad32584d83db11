# drivers/sim: simulated cell devices behind real sockets, and the cellbench-sim program.
# Each device lives in its own folder and library and registers one subcommand in main.cpp.
add_subdirectory(krc)

# Device subcommands: <device>_command.cpp, registered with one line each in main.cpp.
file(GLOB SIM_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_command.cpp)
add_executable(cellbench-sim main.cpp ${SIM_COMMAND_SOURCES})
target_link_libraries(cellbench-sim PRIVATE cellbench::options cellbench::sim_krc CLI11::CLI11)
install(TARGETS cellbench-sim RUNTIME DESTINATION bin)
