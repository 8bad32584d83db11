# iso9283/: pure ISO 9283 library (Eigen only; no I/O, no threads, no clocks).
cellbench_add_library(iso9283
  SOURCES
    src/command_path.cpp
    src/corner_characteristics.cpp
    src/orientation.cpp
    src/path_characteristics.cpp
    src/plane_crossing.cpp
    src/pose_characteristics.cpp
    src/program_builder.cpp
    src/settling_characteristics.cpp
    src/static_compliance.cpp
    src/test_cube.cpp
    src/trajectory.cpp
    src/weaving_characteristics.cpp
  PUBLIC_DEPS Eigen3::Eigen)
