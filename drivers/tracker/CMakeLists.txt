# drivers/tracker: NDI Combined API driver (TX/BX over serial or TCP) and the line-stream ingest.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

cellbench_add_library(tracker
  SOURCES
    src/crc16.cpp
    src/ascii_reply.cpp
    src/tx_reply_parser.cpp
    src/bx_reply_parser.cpp
    src/reply_framer.cpp
    src/ndi_messages.cpp
    src/ndi_command.cpp
    src/tracker_error.cpp
    src/transport.cpp
    src/tcp_transport.cpp
    src/serial_transport.cpp
    src/frame_clock.cpp
    src/sample_queue.cpp
    src/ndi_session.cpp
    src/ndi_link.cpp
    src/line_stream_parser.cpp
    src/line_stream_link.cpp
  PUBLIC_DEPS Threads::Threads
  PRIVATE_DEPS Boost::boost nlohmann_json::nlohmann_json)
