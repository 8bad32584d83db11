#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>
#include <string>

#include "cellbench/cli/command_context.hpp"
#include "cellbench/daemon/config_error.hpp"
#include "cellbench/daemon/control_client.hpp"

namespace CLI {
class App;
}

namespace cellbench::cli {

inline constexpr int kExitRefused = 3;       ///< cellbenchd answered the request with an error
inline constexpr int kExitUnavailable = 69;  ///< EX_UNAVAILABLE: the daemon is not reachable
inline constexpr int kExitConfig = 78;       ///< EX_CONFIG: --config file is invalid

/// Where the commands that talk to cellbenchd find it: --socket, then $CELLBENCH_SOCKET, then
/// daemon.socket of --config, then that of the embedded default configuration.
class DaemonConnection {
 public:
  /// Adds --socket and --config to `cmd`.
  void add_options(CLI::App& cmd);
  /// The socket path to use; throws daemon::ConfigError for a bad --config.
  [[nodiscard]] std::string resolve() const;
  /// Connects to resolve(); throws daemon::ControlClientError naming the socket and a hint.
  [[nodiscard]] daemon::ControlClient connect() const;

 private:
  std::string socket_;
  std::string config_;
};

/// cellbenchd answered a request with a JSON-RPC error (unknown run, busy, bad params, ...).
class RpcFailure : public std::runtime_error {
 public:
  RpcFailure(int code, const std::string& message)
      : std::runtime_error("cellbenchd: " + message + " (code " + std::to_string(code) + ")"),
        code_(code) {}
  [[nodiscard]] int code() const { return code_; }

 private:
  int code_;
};

/// The `result` of a response line, or throws RpcFailure with the daemon's error message and code.
nlohmann::json rpc_result(const std::string& response);

/// Calls `method` and returns its result (rpc_result of the response).
nlohmann::json rpc_call(daemon::ControlClient& client, const std::string& method,
                        const nlohmann::json& params = nlohmann::json::object());

/// Runs `body`, turning connection and config problems into clear messages and exit codes
/// (3 an error answer, 69 unreachable, 78 bad --config, 70 an unexpected answer).
template <typename F>
int run_guarded(CommandContext& ctx, F&& body) {
  try {
    return body();
  } catch (const daemon::ConfigError& e) {
    ctx.err << e.what();
    return kExitConfig;
  } catch (const RpcFailure& e) {
    ctx.err << "cellbench: " << e.what() << "\n";
    return kExitRefused;
  } catch (const daemon::ControlClientError& e) {
    ctx.err << "cellbench: " << e.what() << "\n";
    return kExitUnavailable;
  } catch (const nlohmann::json::exception& e) {
    ctx.err << "cellbench: unexpected answer from cellbenchd: " << e.what() << "\n";
    return kExitSoftware;
  }
}

}  // namespace cellbench::cli
