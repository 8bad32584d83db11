#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "cellbench/daemon/method_registry.hpp"

namespace boost::asio {
class io_context;
}
namespace spdlog {
class logger;
}

namespace cellbench::daemon {

struct ControlServerOptions {
  std::string unix_path;  ///< created 0660; a stale socket file is replaced, a live one is an error
  bool tcp_enabled = false;
  std::string tcp_bind = "127.0.0.1";
  int tcp_port = 0;                        ///< 0 = ephemeral, see tcp_port()
  std::size_t max_line_bytes = 1 << 20;    ///< longer requests get -32600 and are skipped
  std::size_t max_queued_messages = 1024;  ///< per client; beyond it the client is dropped
  std::size_t max_clients = 64;            ///< further connections are closed at once
  std::shared_ptr<spdlog::logger> logger;  ///< required
};

struct ControlStats {
  std::size_t clients = 0;
  std::uint64_t accepted = 0;
  std::uint64_t refused = 0;  ///< over max_clients
  std::uint64_t requests = 0;
  std::uint64_t oversized = 0;
  std::uint64_t dropped_slow = 0;  ///< clients dropped because their queue was full
};

/// The JSON-RPC 2.0 control server: one JSON object per line over a Unix socket and, optionally,
/// loopback TCP (whose clients must call `auth` first). Runs entirely on the given io_context's
/// thread; publish() and stats() may be called from any thread.
class ControlServer {
 public:
  /// Binds the listeners (throws std::runtime_error naming the address) and starts accepting.
  ControlServer(boost::asio::io_context& io, const MethodRegistry& methods,
                ControlServerOptions options);
  /// Closes everything; the io_context must not run handlers of this server afterwards.
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  /// Closes the listeners and every connection, removes the socket file. Io thread only.
  void stop();

  /// The bound TCP port (0 if TCP is off).
  [[nodiscard]] int tcp_port() const;
  [[nodiscard]] const std::string& unix_path() const;

  /// Sends `{"jsonrpc":"2.0","method":topic,"params":params}` to every subscriber of `topic`.
  void publish(const std::string& topic, const nlohmann::json& params);

  [[nodiscard]] ControlStats stats() const;

 private:
  class Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace cellbench::daemon
