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
  PUBLIC_DEPS Threads::Threads
  PRIVATE_DEPS Boost::boost nlohmann_json::nlohmann_json)
