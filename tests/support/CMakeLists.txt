# Helpers shared by the test executables (running a program and capturing its output, ...).
add_library(cellbench_test_support STATIC src/run_process.cpp src/temp_dir.cpp
                                          src/child_process.cpp)
add_library(cellbench::test_support ALIAS cellbench_test_support)
target_include_directories(cellbench_test_support PUBLIC include)
target_link_libraries(cellbench_test_support PRIVATE cellbench::options GTest::gtest)
target_compile_definitions(cellbench_test_support PUBLIC
                           CELLBENCH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../data")

# cellbenchd as a child process and a JSON-RPC connection to it (tests of the daemon as a program).
# A separate library so that tests which never talk to the daemon do not link it.
if(TARGET cellbench::daemon)
  add_library(cellbench_test_daemon STATIC src/rpc_connection.cpp src/daemon_process.cpp
                                           src/wait_for_socket.cpp)
  add_library(cellbench::test_daemon ALIAS cellbench_test_daemon)
  target_include_directories(cellbench_test_daemon PUBLIC include)
  target_link_libraries(cellbench_test_daemon
                        PUBLIC cellbench::daemon nlohmann_json::nlohmann_json Threads::Threads
                        PUBLIC cellbench_test_support PRIVATE cellbench::options)
endif()
