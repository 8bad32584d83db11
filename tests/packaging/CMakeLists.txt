# Install rules, the systemd unit and the Debian package, checked from the build tree.
set(PACKAGING_DEFS
    CELLBENCH_BUILD_DIR="${PROJECT_BINARY_DIR}"
    CELLBENCH_CMAKE="${CMAKE_COMMAND}"
    CELLBENCH_CPACK="${CMAKE_CPACK_COMMAND}"
    CELLBENCH_VERSION="${PROJECT_VERSION}")

cellbench_add_test(packaging_install_test SOURCES install_test.cpp)
target_compile_definitions(packaging_install_test PRIVATE ${PACKAGING_DEFS})
# Everything `cmake --install` installs must be built first.
add_dependencies(packaging_install_test cellbenchd cellbench cellbench-sim)

# Building the .deb takes a while (strip, dpkg-shlibdeps, compression): its own executable and
# label, so `ctest -LE package` leaves it out and `ctest -L package` runs just it.
add_executable(packaging_deb_test deb_test.cpp)
target_link_libraries(packaging_deb_test PRIVATE cellbench::options cellbench::test_support
                                                 GTest::gtest GTest::gtest_main)
target_compile_definitions(packaging_deb_test PRIVATE ${PACKAGING_DEFS})
add_dependencies(packaging_deb_test cellbenchd cellbench cellbench-sim)
gtest_discover_tests(packaging_deb_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 900 LABELS package RUN_SERIAL TRUE)
