# systemd/: the cellbenchd unit, sysusers.d and tmpfiles.d files, installed with the configuration
# examples by install_layout.cmake at install time (the unit's paths follow the install prefix).
install(CODE "
  set(CELLBENCH_SYSTEMD_SOURCE_DIR \"${CMAKE_CURRENT_SOURCE_DIR}\")
  set(CELLBENCH_SYSTEMD_BINARY_DIR \"${CMAKE_CURRENT_BINARY_DIR}/install\")
  set(CELLBENCH_CONFIG_SOURCE_DIR \"${PROJECT_SOURCE_DIR}/config\")
  include(\"${CMAKE_CURRENT_SOURCE_DIR}/install_layout.cmake\")
")
