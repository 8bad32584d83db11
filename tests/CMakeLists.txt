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
add_subdirectory(calib)
add_subdirectory(cli)
