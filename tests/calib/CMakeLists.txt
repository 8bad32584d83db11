# One test executable per calib unit.
foreach(unit point_registration kuka_abc pose_interpolation tool_calibration joint_calibration
        pivot_calibration robust_registration registration_uncertainty online_registration
        time_alignment)
  cellbench_add_test(calib_${unit}_test
    SOURCES ${unit}_test.cpp
    LIBS cellbench::calib)
endforeach()
