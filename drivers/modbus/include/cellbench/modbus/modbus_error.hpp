#pragma once

#include <stdexcept>
#include <string>

namespace cellbench::modbus {

/// A Modbus request or connection failed (libmodbus' message, with what was attempted).
class ModbusError : public std::runtime_error {
 public:
  explicit ModbusError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace cellbench::modbus
