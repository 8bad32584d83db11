# drivers/: one folder per device plus sim/ (the simulated devices).
add_subdirectory(kuka)
add_subdirectory(tracker)
add_subdirectory(modbus)
add_subdirectory(sim)
