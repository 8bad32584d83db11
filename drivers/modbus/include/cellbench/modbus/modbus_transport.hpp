#pragma once

#include <string>

namespace cellbench::modbus {

/// The bit tables an interlock input can live in.
enum class BitTable {
  kCoil,           ///< function 1 (read coils)
  kDiscreteInput,  ///< function 2 (read discrete inputs)
};

/// One Modbus master connection, used from one thread. InterlockMonitor polls through this
/// interface, so the interlock logic is tested without a network (and ModbusClient is the real
/// one over libmodbus). Every failure throws ModbusError; after a failure the caller close()s
/// and connect()s again.
class ModbusTransport {
 public:
  virtual ~ModbusTransport() = default;
  ModbusTransport() = default;
  ModbusTransport(const ModbusTransport&) = delete;
  ModbusTransport& operator=(const ModbusTransport&) = delete;

  virtual void connect() = 0;
  virtual void close() = 0;
  [[nodiscard]] virtual bool connected() const = 0;
  /// Reads one bit of `table` at `address` (0-based protocol address).
  virtual bool read_bit(BitTable table, int address) = 0;
  /// Writes one coil (function 5).
  virtual void write_coil(int address, bool value) = 0;
  /// Where this transport goes, for logs and status ("tcp 127.0.0.1:502 unit 1").
  [[nodiscard]] virtual std::string describe() const = 0;
};

}  // namespace cellbench::modbus
