#pragma once

#include <cstdint>
#include <memory>

#include "cellbench/cell/ndi_tracker_port.hpp"
#include "cellbench/cell/rsi_robot_port.hpp"
#include "cellbench/cell/sim_cell_host.hpp"
#include "cellbench/daemon/daemon.hpp"
#include "cellbench/daemon/robot_port.hpp"
#include "cellbench/daemon/tracker_port.hpp"

namespace cellbench::cell {

/// Raw samples handed to storage while a run was active.
struct RecordingStats {
  std::int64_t run_id = 0;  ///< the run being recorded (0 = none)
  std::uint64_t robot_samples = 0;
  std::uint64_t tracker_samples = 0;
  std::uint64_t refused = 0;  ///< the storage queue was full (counted by Storage as well)
};

/// The cell's devices as the daemon uses them, built from daemon.config():
/// - RsiRobotPort (RSI + EKI) and NdiTrackerPort (NDI tracker), real or, with `sim.krc.enabled` /
///   `sim.tracker.enabled`, connected over loopback to a SimCellHost in this process;
/// - while a run is active (RunManager::current(), polled on the io thread every 20 ms), every
///   robot state and tracker record is enqueued to Storage with the run id;
/// - `samples` notifications at 5 Hz (latest robot state and tracker frames);
/// - `status` sections `robot`, `tracker`, `sim`;
/// - with a simulated device, the control methods `sim.truth` and `sim.fault` (docs/api.md).
///
/// Construct after the Daemon and before Daemon::start() (it registers methods and status
/// sections); robot() and tracker() are valid from construction (not connected before start()).
/// Destroy before the Daemon.
class CellDevices {
 public:
  explicit CellDevices(daemon::Daemon& daemon);
  ~CellDevices();
  CellDevices(const CellDevices&) = delete;
  CellDevices& operator=(const CellDevices&) = delete;

  /// Binds RSI, starts the simulated cell (if any), EKI and the tracker link. Throws
  /// std::runtime_error (e.g. the RSI port is taken); links that fail later reconnect by
  /// themselves.
  void start();
  /// Stops the links, then the simulated cell, and joins every thread. Idempotent.
  void stop();

  daemon::RobotPort& robot();
  daemon::TrackerPort& tracker();
  RsiRobotPort& rsi_robot();
  NdiTrackerPort& ndi_tracker();
  /// The simulated cell, or nullptr (no simulated device, or before start()).
  SimCellHost* sim();
  /// Host seconds per program second divide by this: sim.time_scale with a simulated KRC, else 1.
  [[nodiscard]] double time_scale() const;
  [[nodiscard]] RecordingStats recording() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::cell
