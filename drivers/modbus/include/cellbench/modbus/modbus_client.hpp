#pragma once

#include <memory>
#include <string>

#include "cellbench/modbus/modbus_error.hpp"
#include "cellbench/modbus/modbus_link_config.hpp"
#include "cellbench/modbus/modbus_transport.hpp"

namespace cellbench::modbus {

/// Modbus TCP or RTU master over libmodbus. Not thread-safe: one thread (the poller) uses it.
/// Construction validates the link parameters (throws ModbusError); connect() opens the socket or
/// serial port.
class ModbusClient final : public ModbusTransport {
 public:
  explicit ModbusClient(ModbusLinkConfig config);
  ~ModbusClient() override;

  void connect() override;
  void close() override;
  [[nodiscard]] bool connected() const override { return connected_; }
  bool read_bit(BitTable table, int address) override;
  void write_coil(int address, bool value) override;
  [[nodiscard]] std::string describe() const override;

 private:
  [[nodiscard]] ModbusError error(const std::string& what) const;

  ModbusLinkConfig config_;
  struct Ctx;  // wraps modbus_t
  std::unique_ptr<Ctx> ctx_;
  bool connected_ = false;
};

}  // namespace cellbench::modbus
