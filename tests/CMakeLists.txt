include(GoogleTest)

# Adds one GoogleTest executable per unit: cellbench_add_test(<name> SOURCES ... LIBS ...).
function(cellbench_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE cellbench::options cellbench::test_support ${ARG_LIBS}
                                        GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(support)
# Test folders mirror the source layout; each issue adds its folder with its own CMakeLists.txt.
foreach(dir calib iso9283 drivers/kuka drivers/tracker drivers/modbus drivers/sim daemon cell cli
            orchestrator report packaging integration fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
