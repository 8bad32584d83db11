#pragma once

#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>

namespace cellbench::tracker {

/// A byte link to a tracker. Blocking calls with timeouts, used from one thread (the link thread).
/// Link failures throw TrackerError; a read timeout is not an error (it returns 0 bytes).
class Transport {
 public:
  Transport() = default;
  Transport(const Transport&) = delete;
  Transport& operator=(const Transport&) = delete;
  Transport(Transport&&) = delete;
  Transport& operator=(Transport&&) = delete;
  virtual ~Transport() = default;

  /// Opens (or re-opens) the link; throws TrackerError on failure.
  virtual void open(std::chrono::milliseconds timeout) = 0;
  virtual void close() noexcept = 0;
  [[nodiscard]] virtual bool is_open() const = 0;
  /// Writes all bytes; throws TrackerError on failure or timeout.
  virtual void write(std::string_view bytes, std::chrono::milliseconds timeout) = 0;
  /// Appends what arrives within `timeout` (at least 1 byte, up to `max`) to `out`; returns the
  /// count, 0 on timeout. Throws TrackerError if the link is closed or broken.
  virtual std::size_t read_some(std::string& out, std::size_t max,
                                std::chrono::milliseconds timeout) = 0;
  /// Reads and returns whatever is already waiting, without blocking (stale bytes).
  std::size_t drain(std::string& out);

  /// True for serial links: break, baud change.
  [[nodiscard]] virtual bool is_serial() const { return false; }
  /// Sends an RS-232 break (after flushing both directions, as ndicapi does). No-op elsewhere.
  virtual void send_break() {}
  /// Changes the host baud rate; serial only.
  virtual void set_baud(unsigned /*baud*/) {}
  /// A short name for logs and errors, e.g. "tcp 127.0.0.1:8765".
  [[nodiscard]] virtual std::string describe() const = 0;
};

}  // namespace cellbench::tracker
