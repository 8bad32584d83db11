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

cellbench_add_test(kuka_eki_messages_test
  SOURCES eki_messages_test.cpp
  LIBS cellbench::kuka pugixml::pugixml)

# Reads drivers/kuka/krc/; uses the simulator's RSI config reader (the same file configures it).
cellbench_add_test(kuka_krc_files_test
  SOURCES krc_files_test.cpp
  LIBS cellbench::kuka cellbench::sim_krc pugixml::pugixml)
target_compile_definitions(kuka_krc_files_test PRIVATE
  CELLBENCH_KRC_DIR="${PROJECT_SOURCE_DIR}/drivers/kuka/krc")
cellbench_regex_sources(krc_files_test.cpp)
