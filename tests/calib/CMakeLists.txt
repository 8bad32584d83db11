cellbench_add_test(calib_point_registration_test
  SOURCES point_registration_test.cpp
  LIBS cellbench::calib)

cellbench_add_test(calib_registration_kernel_test
  SOURCES registration_kernel_test.cpp
  LIBS cellbench::calib)
target_include_directories(calib_registration_kernel_test PRIVATE ${PROJECT_SOURCE_DIR}/calib/src)
