# The simulated KUKA controller: RSI sender, EKI server, KR16-like kinematics and motion.
find_package(Boost 1.74 REQUIRED)
find_package(pugixml REQUIRED)
find_package(Threads REQUIRED)

file(GLOB SIM_KRC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
cellbench_add_library(sim_krc
  SOURCES ${SIM_KRC_SOURCES}
  PUBLIC_DEPS cellbench::kuka
  PRIVATE_DEPS cellbench::calib Boost::headers pugixml::pugixml Eigen3::Eigen Threads::Threads)
