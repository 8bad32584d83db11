cmake_minimum_required(VERSION 3.25)
project(cellbench VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Measurement daemon for industrial-robot test cells (ISO 9283, base/tool calibration)")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CELLBENCH_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(CELLBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CELLBENCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CELLBENCH_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CELLBENCH_FUZZ "Build only the libFuzzer targets of tests/fuzz (clang; the fuzz preset)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(cmake/CellbenchOptions.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

# The fuzz preset builds the parser sources the fuzz targets need and the targets, nothing else.
if(CELLBENCH_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(calib)
add_subdirectory(iso9283)
add_subdirectory(drivers)
add_subdirectory(daemon)
add_subdirectory(config)
add_subdirectory(systemd)
include(cmake/CellbenchPackaging.cmake)

if(CELLBENCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(CELLBENCH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
