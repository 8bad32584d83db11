cellbench_add_test(tracker_sim_link_test SOURCES tracker_sim_link_test.cpp
  LIBS cellbench::tracker cellbench::sim_tracker)
cellbench_add_test(tracker_sim_fault_test SOURCES tracker_sim_fault_test.cpp
  LIBS cellbench::tracker cellbench::sim_tracker)
cellbench_add_test(tracker_sim_device_test SOURCES tracker_sim_device_test.cpp
  LIBS cellbench::tracker cellbench::sim_tracker)
