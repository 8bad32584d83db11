cellbench_add_test(iso9283_geometry_test
  SOURCES test_cube_test.cpp orientation_test.cpp program_builder_test.cpp
  LIBS cellbench::iso9283)

cellbench_add_test(iso9283_pose_test
  SOURCES pose_characteristics_test.cpp settling_characteristics_test.cpp static_compliance_test.cpp
  LIBS cellbench::iso9283)

cellbench_add_test(iso9283_path_test
  SOURCES command_path_test.cpp plane_crossing_test.cpp path_characteristics_test.cpp
          corner_characteristics_test.cpp weaving_characteristics_test.cpp
  LIBS cellbench::iso9283)
