#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cellbench/daemon/control_client.hpp"

namespace cellbench::test {

/// A JSON-RPC error response, as RpcConnection::result() throws it.
class RpcCallError : public std::runtime_error {
 public:
  RpcCallError(std::string method, int code, const std::string& message)
      : std::runtime_error(method + ": error " + std::to_string(code) + ": " + message),
        method_(std::move(method)),
        code_(code) {}
  [[nodiscard]] int code() const { return code_; }
  [[nodiscard]] const std::string& method() const { return method_; }

 private:
  std::string method_;
  int code_;
};

/// A notification as it arrived; t_recv_us is host steady_clock (CLOCK_MONOTONIC) µs, the clock
/// cellbenchd stamps its samples with ("t_host_us").
struct ReceivedNotification {
  nlohmann::json message;  ///< {"jsonrpc","method","params"}
  std::int64_t t_recv_us = 0;
};

/// A test's connection to cellbenchd over the control socket. A reader thread takes every line as
/// it arrives, stamps it, and sorts it: responses (anything with an "id", batches) go to the
/// callers, notifications to a queue that wait_notification() searches, and to a history.
/// Thread-safe; the destructor joins the reader.
class RpcConnection {
 public:
  using Clock = std::chrono::steady_clock;
  using Predicate = std::function<bool(const nlohmann::json& notification)>;

  /// Throws daemon::ControlClientError when nothing listens on `socket_path`.
  explicit RpcConnection(const std::string& socket_path);
  ~RpcConnection();
  RpcConnection(const RpcConnection&) = delete;
  RpcConnection& operator=(const RpcConnection&) = delete;
  RpcConnection(RpcConnection&&) = delete;
  RpcConnection& operator=(RpcConnection&&) = delete;

  /// Sends a request with a fresh id and returns the whole response object. Throws
  /// std::runtime_error when no response arrives within `timeout` or the connection closes.
  nlohmann::json call(const std::string& method,
                      const nlohmann::json& params = nlohmann::json::object(),
                      std::chrono::milliseconds timeout = std::chrono::seconds(60));
  /// call() and its "result"; an error response throws RpcCallError.
  nlohmann::json result(const std::string& method,
                        const nlohmann::json& params = nlohmann::json::object(),
                        std::chrono::milliseconds timeout = std::chrono::seconds(60));

  /// Writes bytes as they are (malformed requests).
  void send_raw(const std::string& bytes);
  /// The oldest response not yet claimed by call() (for requests sent with send_raw), or nothing
  /// on timeout / end of stream.
  std::optional<nlohmann::json> next_response(std::chrono::milliseconds timeout);

  /// Removes notifications from the queue up to and including the first that satisfies `pred`,
  /// and returns it; nothing if none arrives within `timeout`. Skipped ones stay in history().
  std::optional<ReceivedNotification> wait_notification(const Predicate& pred,
                                                        std::chrono::milliseconds timeout);
  /// Every notification received so far, oldest first.
  [[nodiscard]] std::vector<ReceivedNotification> history() const;

  /// subscribe {topics}; throws RpcCallError on an error response.
  void subscribe(const std::vector<std::string>& topics);

  /// The daemon closed the connection (or it broke).
  [[nodiscard]] bool closed() const;
  /// Waits up to `timeout` for the end of the stream.
  bool wait_closed(std::chrono::milliseconds timeout);

  static std::int64_t now_us();

 private:
  void read_loop();

  daemon::ControlClient client_;
  std::mutex send_mutex_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<nlohmann::json> responses_;
  std::deque<ReceivedNotification> notifications_;
  std::vector<ReceivedNotification> history_;
  bool closed_ = false;
  bool stop_ = false;
  std::int64_t next_id_ = 1;
  std::thread reader_;
};

}  // namespace cellbench::test
