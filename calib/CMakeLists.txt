# calib/: pure calibration library (Eigen only; no I/O, no threads, no clocks).
cellbench_add_library(calib
  SOURCES
    src/point_registration.cpp
    src/registration_kernel.cpp
    src/horn_eigen.cpp
    src/kuka_abc.cpp
    src/pose_checks.cpp
    src/pose_interpolation.cpp
    src/tool_calibration.cpp
    src/joint_calibration.cpp
    src/pivot_calibration.cpp
    src/robust_registration.cpp
    src/registration_uncertainty.cpp
    src/online_registration.cpp
    src/drift_monitor.cpp
    src/time_alignment.cpp
    src/calibration_pose_set.cpp
  PUBLIC_DEPS Eigen3::Eigen)
