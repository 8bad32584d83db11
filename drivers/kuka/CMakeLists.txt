# drivers/kuka: RSI (UDP state stream and corrections) and EKI (TCP motion commands).
# Controller-side files (KRL, EKI and RSI configuration) live in krc/ and are checked by
# tests/drivers/kuka/krc_files_test.cpp.
find_package(Boost 1.74 REQUIRED)
find_package(pugixml REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

cellbench_add_library(kuka
  SOURCES src/rsi_parser.cpp src/rsi_writer.cpp src/correction_limiter.cpp
          src/latency_histogram.cpp src/rsi_link.cpp src/xml_record_splitter.cpp
          src/eki_messages.cpp src/eki_client.cpp
  PRIVATE_DEPS Boost::headers spdlog::spdlog pugixml::pugixml Threads::Threads)

# The controller-side files go to the cell PC too (copied to the KRC from there, krc/INSTALL.md).
install(FILES krc/cellbench.src krc/cellbench.dat krc/CellbenchEki.xml krc/cellbench_rsi_ethernet.xml
              krc/INSTALL.md
        DESTINATION share/cellbench/krc)
