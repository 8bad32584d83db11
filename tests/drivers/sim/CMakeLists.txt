cellbench_add_test(sim_rsi_loopback_test
  SOURCES rsi_loopback_test.cpp
  LIBS cellbench::kuka cellbench::sim_krc)
