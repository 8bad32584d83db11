#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace cellbench::daemon {

/// The daemon cannot be reached, or the connection broke; the message says which and how to fix it.
class ControlClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A blocking client of the control API (the cellbench CLI, tests): line-framed JSON-RPC over a
/// Unix socket or loopback TCP. Move-only; closes its socket.
class ControlClient {
 public:
  static ControlClient connect_unix(const std::string& path);
  static ControlClient connect_tcp(const std::string& host, int port);

  ControlClient(ControlClient&& other) noexcept;
  ControlClient& operator=(ControlClient&& other) noexcept;
  ControlClient(const ControlClient&) = delete;
  ControlClient& operator=(const ControlClient&) = delete;
  ~ControlClient();

  /// Writes bytes as they are (tests send malformed requests with it).
  void send_raw(std::string_view bytes);
  /// The next line (without '\n'), or nothing on timeout or end of stream (see eof()).
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);
  [[nodiscard]] bool eof() const { return eof_; }

  /// Sends a request with a fresh id and returns its response line; notifications that arrive
  /// first are kept for next_notification(). `params_json` must be a JSON object.
  /// Throws ControlClientError on timeout or a closed connection.
  std::string call(const std::string& method, const std::string& params_json = "{}",
                   std::chrono::milliseconds timeout = std::chrono::seconds(10));
  /// The next notification line (kept ones first).
  std::optional<std::string> next_notification(std::chrono::milliseconds timeout);

  [[nodiscard]] int fd() const { return fd_; }

 private:
  explicit ControlClient(int fd) : fd_(fd) {}
  int fd_ = -1;
  std::string buffer_;
  std::deque<std::string> notifications_;
  std::int64_t next_id_ = 1;
  bool eof_ = false;
};

}  // namespace cellbench::daemon
