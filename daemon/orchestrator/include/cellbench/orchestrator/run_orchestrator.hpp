#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "cellbench/daemon/cell_calibration.hpp"
#include "cellbench/daemon/run_driver.hpp"
#include "cellbench/orchestrator/orchestrator_options.hpp"

namespace cellbench::daemon {
class Daemon;
class RobotPort;
class TrackerPort;
}  // namespace cellbench::daemon

namespace cellbench::orchestrator {

/// The run orchestrator: executes calibration, validation and ISO 9283 test runs with the robot
/// and the tracker, one at a time, on its own worker thread (docs/architecture.md,
/// "Orchestration"; docs/api.md for its methods and notifications).
///
/// Construction registers the control methods `calibrate`, `test.start`, `calibration.get` and
/// `calibration.set`, the `orchestrator` status section, installs the RunManager's driver and
/// loads the current calibration (the newest stored one): construct it before Daemon::start(),
/// start() it after. Every RunManager call is posted to the io thread; on_transition() only
/// records the change, stops the robot on pause, abort and fail, and wakes the worker. stop() (and
/// the destructor) interrupts every wait and joins the worker; it never blocks on the io thread.
/// The internal state stays referenced by the daemon's method registry until the Daemon is
/// destroyed, so the orchestrator may be destroyed before or after Daemon::wait(); after stop()
/// its methods answer -32603 and transitions are ignored. The robot and tracker ports must
/// outlive stop().
class RunOrchestrator final : public daemon::RunDriver {
 public:
  RunOrchestrator(daemon::Daemon& daemon, daemon::RobotPort& robot, daemon::TrackerPort& tracker,
                  OrchestratorOptions options);
  ~RunOrchestrator() override;
  RunOrchestrator(const RunOrchestrator&) = delete;
  RunOrchestrator& operator=(const RunOrchestrator&) = delete;

  /// Before start(): `open_reason()` returns "" when motion is permitted (interlocks closed), else
  /// why not; checked before every move (a refused move pauses the run, never auto-resumed).
  void set_motion_permit(std::function<std::string()> open_reason);
  /// Before start(): called on the io thread after every transition of a run (running = not
  /// terminal, alarm = the run raised a drift alarm or failed), e.g. for the PLC outputs.
  void on_run_state(std::function<void(bool running, bool alarm)> cb);
  /// Any thread (an interlock opened): stops the robot at once and pauses the active run.
  void interlock_open(const std::string& reason);

  /// Starts the worker thread (idempotent).
  void start();
  /// Interrupts the active run's waits (the run is left to the daemon's shutdown, which marks it
  /// interrupted), stops the robot if it was moving for a run, and joins the worker. Idempotent.
  void stop();

  /// io thread (RunManager): records the transition; pause/abort/fail stop the robot at once.
  void on_transition(std::int64_t run_id, const daemon::RunTransition& transition) override;

  /// The calibration tests are measured with (nullopt before the first one). Any thread.
  [[nodiscard]] std::optional<daemon::CellCalibration> calibration() const;
  /// {"busy","run_id","phase","latency_s","calibration_id"} (the `orchestrator` status section).
  [[nodiscard]] nlohmann::json status() const;

  class Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace cellbench::orchestrator
