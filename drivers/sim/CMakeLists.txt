# drivers/sim: simulated cell devices behind real sockets, and the cellbench-sim program.
# Each device lives in its own folder and library and registers one subcommand in main.cpp.
add_subdirectory(krc)

add_executable(cellbench-sim main.cpp krc_command.cpp)
target_link_libraries(cellbench-sim PRIVATE cellbench::options cellbench::sim_krc CLI11::CLI11)
install(TARGETS cellbench-sim RUNTIME DESTINATION bin)
