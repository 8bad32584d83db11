# The cellbench command-line client. Command groups live in cellbench::cli so tests can link them.
# One source file per command group (src/<group>_commands.cpp), registered in src/cli_app.cpp.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
cellbench_add_library(cli
  SOURCES ${CLI_SOURCES}
  PUBLIC_DEPS cellbench::calib cellbench::iso9283 cellbench::daemon
  PRIVATE_DEPS nlohmann_json::nlohmann_json CLI11::CLI11 cellbench::tracker cellbench::kuka
               cellbench::report)

add_executable(cellbench main.cpp)
target_link_libraries(cellbench PRIVATE cellbench::options cellbench::cli)
install(TARGETS cellbench RUNTIME DESTINATION bin)
