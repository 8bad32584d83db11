find_package(pugixml REQUIRED)

cellbench_add_test(kuka_rsi_parser_test
  SOURCES rsi_parser_test.cpp
  LIBS cellbench::kuka pugixml::pugixml)

cellbench_add_test(kuka_rsi_writer_test
  SOURCES rsi_writer_test.cpp
  LIBS cellbench::kuka pugixml::pugixml)

cellbench_add_test(kuka_spsc_ring_test
  SOURCES spsc_ring_test.cpp
  LIBS cellbench::kuka)
