# calib/: pure calibration library (Eigen only; no I/O, no threads, no clocks).
cellbench_add_library(calib
  SOURCES
    src/point_registration.cpp
    src/registration_kernel.cpp
    src/horn_eigen.cpp
  PUBLIC_DEPS Eigen3::Eigen)
