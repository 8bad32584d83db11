#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "cellbench/daemon/config.hpp"

namespace boost::asio {
class io_context;
}
namespace spdlog {
class logger;
}

namespace cellbench::daemon {

class ControlServer;
class MethodRegistry;
class RunManager;
class Storage;

/// Protocol version reported by `status` (bumped on incompatible control-API changes).
inline constexpr int kControlProtocolVersion = 1;

struct DaemonOptions {
  bool handle_signals = false;             ///< SIGTERM/SIGINT -> request_stop() (cellbenchd main)
  std::shared_ptr<spdlog::logger> logger;  ///< required; its sinks (plus the `log` topic) are used
};

/// cellbenchd's core: storage (own writer thread), the control server and the run manager on one
/// Boost.Asio io_context thread. Construction opens the database (throws StorageError); start()
/// binds the control sockets (throws std::runtime_error) and runs the io thread; the destructor
/// stops and joins every thread.
///
/// Integration seams: methods() to add control-API methods before start(); io() for device links
/// on the same io_context; runs() (io thread) and RunManager::set_driver() for the orchestrator;
/// storage() for samples; publish() for notifications; add_status_section() for `status`.
class Daemon {
 public:
  Daemon(Config config, DaemonOptions options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  void start();
  /// Asks for a clean shutdown; any thread, idempotent.
  void request_stop();
  /// Blocks until the io thread has ended (after request_stop() or a signal).
  void wait();

  [[nodiscard]] const Config& config() const;
  [[nodiscard]] std::int64_t config_snapshot_id() const;
  MethodRegistry& methods();
  RunManager& runs();
  Storage& storage();
  ControlServer& control();
  boost::asio::io_context& io();
  /// The daemon's logger (the caller's sinks plus the `log` topic), for device layers.
  [[nodiscard]] std::shared_ptr<spdlog::logger> logger() const;

  /// Runs `f` on the io thread.
  void post(std::function<void()> f);
  /// Publishes a notification to the subscribers of `topic` (any thread).
  void publish(const std::string& topic, const nlohmann::json& params);
  /// Adds `name: provider()` to the `status` result. Before start().
  void add_status_section(const std::string& name, std::function<nlohmann::json()> provider);
  /// Before start(): `f` runs on the io thread when shutdown begins (signal or request_stop()),
  /// before the run is interrupted and the sockets close (e.g. sd_notify STOPPING=1).
  void on_stopping(std::function<void()> f);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::daemon
