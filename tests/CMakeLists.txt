include(GoogleTest)

# Adds one GoogleTest executable per unit: cellbench_add_test(<name> SOURCES ... LIBS ...).
# cellbench_add_test(NAME SOURCES ... LIBS ... [TIMED_CELL])
# TIMED_CELL: the tests run a time-scaled simulated cell and check timing against its truth; ctest
# runs no two such tests at once (resource lock "timed_cell"), so that under `ctest -j` on two
# cores one cell never starves another (short tests still run beside them).
function(cellbench_add_test name)
  cmake_parse_arguments(ARG "TIMED_CELL" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE cellbench::options cellbench::test_support ${ARG_LIBS}
                                        GTest::gtest GTest::gtest_main)
  set(props TIMEOUT 300)
  if(ARG_TIMED_CELL)
    list(APPEND props RESOURCE_LOCK timed_cell)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

add_subdirectory(support)
# Test folders mirror the source layout; each issue adds its folder with its own CMakeLists.txt.
foreach(dir calib iso9283 drivers/kuka drivers/tracker drivers/modbus drivers/sim daemon cell cli
            orchestrator report packaging integration fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
