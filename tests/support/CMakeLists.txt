# Helpers shared by the test executables (running a program and capturing its output, ...).
add_library(cellbench_test_support STATIC src/run_process.cpp src/temp_dir.cpp)
add_library(cellbench::test_support ALIAS cellbench_test_support)
target_include_directories(cellbench_test_support PUBLIC include)
target_link_libraries(cellbench_test_support PRIVATE cellbench::options GTest::gtest)
target_compile_definitions(cellbench_test_support PUBLIC
                           CELLBENCH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../data")
