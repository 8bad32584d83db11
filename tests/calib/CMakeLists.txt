cellbench_add_test(calib_registration_kernel_test
  SOURCES registration_kernel_test.cpp
  LIBS cellbench::calib)
target_include_directories(calib_registration_kernel_test PRIVATE ${PROJECT_SOURCE_DIR}/calib/src)
# One test executable per calib unit.
foreach(unit point_registration kuka_abc pose_interpolation tool_calibration joint_calibration
        pivot_calibration robust_registration registration_uncertainty online_registration
        time_alignment)
  cellbench_add_test(calib_${unit}_test
    SOURCES ${unit}_test.cpp
    LIBS cellbench::calib)
endforeach()

# The calibration pose set is also checked against the simulated KR16's reach.
cellbench_add_test(calib_calibration_pose_set_test
  SOURCES calibration_pose_set_test.cpp
  LIBS cellbench::calib cellbench::sim_krc)
