#pragma once

#include <memory>
#include <string>

#include "cellbench/tracker/transport.hpp"

namespace cellbench::tracker {

/// RS-232 link through Boost.Asio serial_port: 8N1, no handshake, baud as configured (9600 after
/// power-up or reset). Works on real UARTs, USB adapters and pseudo-terminals.
class SerialTransport final : public Transport {
 public:
  SerialTransport(std::string device, unsigned baud = 9600);
  ~SerialTransport() override;

  void open(std::chrono::milliseconds timeout) override;
  void close() noexcept override;
  [[nodiscard]] bool is_open() const override;
  void write(std::string_view bytes, std::chrono::milliseconds timeout) override;
  std::size_t read_some(std::string& out, std::size_t max,
                        std::chrono::milliseconds timeout) override;
  [[nodiscard]] bool is_serial() const override { return true; }
  /// tcflush(TCIOFLUSH) then tcsendbreak(), exactly as ndicapi's ndiSerialBreak. On a pty the
  /// break itself is a no-op in the kernel; the simulator sees the flush (docs/tracker.md).
  void send_break() override;
  void set_baud(unsigned baud) override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] unsigned baud() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::tracker
