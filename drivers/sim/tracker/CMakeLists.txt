# drivers/sim/tracker: the simulated NDI tracker (protocol engine + TCP/pty server).
find_package(Threads REQUIRED)
cellbench_add_library(sim_tracker
  SOURCES
    src/scripted_trajectory.cpp
    src/ndi_device.cpp
    src/tracker_sim_server.cpp
  PUBLIC_DEPS Threads::Threads
  PRIVATE_DEPS cellbench::tracker Eigen3::Eigen util)
