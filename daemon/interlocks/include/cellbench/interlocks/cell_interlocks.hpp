#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace cellbench::daemon {
class Daemon;
}
namespace cellbench::modbus {
class InterlockMonitor;
struct InterlockEvent;
}  // namespace cellbench::modbus
namespace cellbench::sim_plc {
class SimPlc;
}

namespace cellbench::interlocks {

/// The cell's safety interlocks (door closed, e-stop healthy, robot ready) read from the PLC over
/// Modbus (config `plc`), and the outputs cellbench drives (test running, alarm). With
/// `sim.plc.enabled` it starts the simulated PLC in-process (loopback, all inputs closed) and
/// registers `sim.plc.set {input, closed}`, `sim.plc.freeze {frozen}` and `sim.plc.get {}`.
/// Without a `plc` section it is disabled: all_closed() is true and nothing is polled.
///
/// Fail safe: the chain is open until the first good poll and whenever the PLC does not answer.
/// The run orchestrator connects on_open() (stop the robot at once, then pause the run) and may
/// connect on_close() (auto resume is not done: an operator resumes); it calls set_run_state()
/// on every run transition. Construct before Daemon::start() (status section `plc`, methods);
/// stop the daemon (request_stop() + wait()) before destroying this.
class CellInterlocks {
 public:
  explicit CellInterlocks(daemon::Daemon& daemon);
  ~CellInterlocks();
  CellInterlocks(const CellInterlocks&) = delete;
  CellInterlocks& operator=(const CellInterlocks&) = delete;

  /// Before start(). `cb(reason)` runs on the PLC poller thread when the chain opens (an input
  /// opened or the link went down; reason e.g. "door_closed open", "PLC link down: ..."). It must
  /// not block: stop the robot, post the pause with Daemon::post().
  void on_open(std::function<void(std::string reason)> cb);
  /// Before start(). Runs on the poller thread when every input is closed again.
  void on_close(std::function<void()> cb);

  /// Starts the simulated PLC (if enabled) and the poller. Throws std::runtime_error if the
  /// simulated PLC cannot listen.
  void start();
  /// Stops the poller, then the simulated PLC. Idempotent.
  void stop();

  [[nodiscard]] bool enabled() const;
  /// True when nothing is open (always true when disabled). Any thread.
  [[nodiscard]] bool all_closed() const;
  /// Why the chain is open ("" when closed).
  [[nodiscard]] std::string open_reason() const;
  /// Sets the `test_running` and `alarm` outputs (written at the next poll). Any thread.
  void set_run_state(bool running, bool alarm);
  /// The `plc` status section.
  [[nodiscard]] nlohmann::json status() const;
  /// The in-process simulated PLC, or nullptr (tests flip inputs on it).
  [[nodiscard]] sim_plc::SimPlc* sim();

 private:
  void handle(const modbus::InterlockEvent& e);
  void register_sim_methods();

  daemon::Daemon& daemon_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::interlocks
