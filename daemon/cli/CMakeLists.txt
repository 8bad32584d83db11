# The cellbench command-line client. Command groups live in cellbench::cli so tests can link them.
cellbench_add_library(cli
  SOURCES
    src/csv_table.cpp
    src/calib_commands.cpp
    src/cli_app.cpp
  PUBLIC_DEPS cellbench::calib
  PRIVATE_DEPS nlohmann_json::nlohmann_json CLI11::CLI11)

add_executable(cellbench main.cpp)
target_link_libraries(cellbench PRIVATE cellbench::options cellbench::cli)
install(TARGETS cellbench RUNTIME DESTINATION bin)
