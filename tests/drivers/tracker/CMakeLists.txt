cellbench_add_test(tracker_crc16_test SOURCES tracker_crc16_test.cpp LIBS cellbench::tracker)
cellbench_add_test(tracker_tx_parser_test SOURCES tracker_tx_parser_test.cpp LIBS cellbench::tracker)
cellbench_add_test(tracker_bx_parser_test SOURCES tracker_bx_parser_test.cpp LIBS cellbench::tracker)
cellbench_add_test(tracker_framer_test SOURCES tracker_framer_test.cpp LIBS cellbench::tracker)
cellbench_add_test(tracker_frame_clock_test SOURCES tracker_frame_clock_test.cpp LIBS cellbench::tracker)
cellbench_add_test(tracker_sample_queue_test SOURCES tracker_sample_queue_test.cpp LIBS cellbench::tracker)
cellbench_add_test(tracker_line_stream_test SOURCES tracker_line_stream_test.cpp
  LIBS cellbench::tracker nlohmann_json::nlohmann_json)
cellbench_add_test(tracker_messages_test SOURCES tracker_messages_test.cpp LIBS cellbench::tracker)
