#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cellbench/test/child_process.hpp"
#include "cellbench/test/rpc_connection.hpp"

namespace cellbench::test {

/// cellbenchd (the built binary) as a child process of a test, in a directory of its own:
/// DIR/cellbenchd.json (the config), DIR/state (--state-dir), DIR/d.sock (--socket) and
/// DIR/cellbenchd.log (its stdout and stderr, appended over restarts). start() again after a
/// kill or stop restarts it on the same state directory. The destructor SIGKILLs a running one.
class DaemonProcess {
 public:
  /// `config` is written with daemon.state_dir and daemon.socket set to the paths below;
  /// sim_config() makes one from config/sim.json.
  DaemonProcess(std::string binary, std::filesystem::path dir, const nlohmann::json& config);
  ~DaemonProcess() = default;
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  /// The document in `sim_json_path` with `patch` applied as a JSON merge patch (RFC 7386:
  /// objects merge, everything else replaces, null deletes).
  static nlohmann::json sim_config(const std::filesystem::path& sim_json_path,
                                   const nlohmann::json& patch = nlohmann::json::object());

  /// Spawns cellbenchd --config --state-dir --socket (plus `extra_args`). Throws if running.
  void start(const std::vector<std::string>& extra_args = {});
  /// Waits until the socket accepts a connection and returns it. Throws std::runtime_error (with
  /// the end of the log) if the daemon exits first or `timeout` passes.
  std::unique_ptr<RpcConnection> connect(
      std::chrono::milliseconds timeout = std::chrono::seconds(60));
  /// start() + connect().
  std::unique_ptr<RpcConnection> start_and_connect();

  void signal(int sig) const;
  /// SIGKILL and reap: the crash case.
  void kill9();
  /// SIGTERM and wait for the exit status (nothing if it did not stop within `timeout`).
  std::optional<int> terminate(std::chrono::milliseconds timeout = std::chrono::seconds(60));
  std::optional<int> wait_exit(std::chrono::milliseconds timeout = std::chrono::seconds(60));
  [[nodiscard]] bool running();

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  [[nodiscard]] std::string config_path() const { return (dir_ / "cellbenchd.json").string(); }
  [[nodiscard]] std::string state_dir() const { return (dir_ / "state").string(); }
  [[nodiscard]] std::string socket_path() const { return (dir_ / "d.sock").string(); }
  [[nodiscard]] std::string log_path() const { return (dir_ / "cellbenchd.log").string(); }
  /// The log so far (all starts); its last `max_chars` characters.
  [[nodiscard]] std::string log(std::size_t max_chars = 20000) const;

 private:
  std::string binary_;
  std::filesystem::path dir_;
  std::unique_ptr<ChildProcess> child_;
};

}  // namespace cellbench::test
