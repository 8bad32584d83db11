cellbench_add_test(calib_point_registration_test
  SOURCES point_registration_test.cpp
  LIBS cellbench::calib)
