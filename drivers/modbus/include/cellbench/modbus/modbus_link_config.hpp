#pragma once

#include <string>

namespace cellbench::modbus {

/// Where the PLC is: Modbus TCP (host, port) or Modbus RTU on a serial line.
struct ModbusLinkConfig {
  enum class Kind { kTcp, kRtu };
  Kind kind = Kind::kTcp;
  std::string host = "127.0.0.1";  ///< tcp: IPv4 address or host name
  int port = 502;                  ///< tcp
  std::string device;              ///< rtu: e.g. /dev/ttyUSB1
  int baud = 19200;                ///< rtu
  char parity = 'E';               ///< rtu: 'N', 'E' or 'O'
  int data_bits = 8;               ///< rtu
  int stop_bits = 1;               ///< rtu
  int unit_id = 1;                 ///< slave / unit identifier
  int response_timeout_ms = 200;   ///< a request without an answer in this time fails
};

}  // namespace cellbench::modbus
