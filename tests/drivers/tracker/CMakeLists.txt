cellbench_add_test(tracker_crc16_test SOURCES tracker_crc16_test.cpp LIBS cellbench::tracker)
cellbench_add_test(tracker_tx_parser_test SOURCES tracker_tx_parser_test.cpp LIBS cellbench::tracker)
cellbench_add_test(tracker_bx_parser_test SOURCES tracker_bx_parser_test.cpp LIBS cellbench::tracker)
cellbench_add_test(tracker_framer_test SOURCES tracker_framer_test.cpp LIBS cellbench::tracker)
