# daemon/: wiring, control API, orchestration, storage, systemd integration, and the cellbench CLI.
find_package(Threads REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(spdlog REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# config/sim.json is compiled into the daemon as its default configuration.
set(CELLBENCH_SIM_JSON_FILE ${PROJECT_SOURCE_DIR}/config/sim.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CELLBENCH_SIM_JSON_FILE})
file(READ ${CELLBENCH_SIM_JSON_FILE} CELLBENCH_SIM_JSON)
configure_file(src/embedded_config.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp @ONLY)

file(GLOB DAEMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
cellbench_add_library(daemon
  SOURCES ${DAEMON_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp
  # Public headers use calib (CalibError), kuka (robot_port.hpp: MoveCommand), iso9283
  # (iso9283_json.hpp) and json.
  PUBLIC_DEPS Threads::Threads cellbench::calib cellbench::kuka cellbench::iso9283
              nlohmann_json::nlohmann_json
  PRIVATE_DEPS Boost::headers spdlog::spdlog SQLite::SQLite3 PkgConfig::LIBSYSTEMD)
# Asio is used header-only; one io_context thread, no Boost.System library needed.
target_compile_definitions(cellbench_daemon PRIVATE BOOST_ASIO_NO_DEPRECATED)

add_subdirectory(cell)
add_subdirectory(interlocks)
add_subdirectory(orchestrator)

add_executable(cellbenchd cellbenchd_main.cpp)
target_link_libraries(cellbenchd PRIVATE cellbench::options cellbench::daemon cellbench::cell
                                         cellbench::interlocks cellbench::orchestrator CLI11::CLI11 spdlog::spdlog
                                         PkgConfig::LIBSYSTEMD)
install(TARGETS cellbenchd RUNTIME DESTINATION bin)

add_subdirectory(report)
add_subdirectory(cli)
