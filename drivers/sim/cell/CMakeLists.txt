# drivers/sim/cell: joins the simulated KRC and the simulated tracker (the tracker observes the
# KRC's true TCP).
find_package(Threads REQUIRED)
cellbench_add_library(sim_cell
  SOURCES src/krc_truth_adapter.cpp
  PUBLIC_DEPS cellbench::sim_krc cellbench::sim_tracker
  PRIVATE_DEPS cellbench::calib Eigen3::Eigen Threads::Threads)
