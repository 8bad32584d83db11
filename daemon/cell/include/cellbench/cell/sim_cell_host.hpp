#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "cellbench/daemon/config.hpp"
#include "cellbench/kuka/kuka_pose.hpp"
#include "cellbench/sim_krc/sim_krc.hpp"
#include "cellbench/sim_tracker/sim_fault.hpp"
#include "cellbench/sim_tracker/sim_tracker_config.hpp"
#include "cellbench/sim_tracker/tracker_sim_server.hpp"

namespace cellbench::cell {

/// The simulated cell's truth at one host instant.
struct SimTruthAt {
  std::int64_t t_host_us = 0;
  double t_sim_s = 0.0;                       ///< the KRC's simulated time of t_host_us
  kuka::KukaPose flange;                      ///< true flange pose in the robot base frame
  std::array<double, 3> p_marker_robot_mm{};  ///< true marker position, robot base frame
};

/// The simulated KRC's RSI sender as last seen by the host's watchdog (every 20 ms).
struct SimRsiSnapshot {
  std::string state = "starting";  ///< sim_krc::to_string(RsiSenderState)
  std::string message;             ///< why it ended (RSITimeout text), "" while running
  std::uint64_t sent = 0;          ///< datagrams of the current sender
  std::uint64_t late = 0;
};

/// What SimCellHost builds from the config (exposed for tests and `sim.truth`).
struct SimCellSettings {
  bool krc_enabled = false;
  bool tracker_enabled = false;
  sim_krc::SimKrcConfig krc;
  sim_tracker::SimTrackerConfig tracker;
  std::uint16_t tracker_tcp_port = 0;  ///< 0 = ephemeral
  /// True marker position in the flange frame (tool.p_flange_tool_mm + the offset error).
  std::array<double, 3> p_flange_marker_mm{};
  bool rsi_restart = true;  ///< restart RSI after an RSITimeout (as an operator would)

  /// From the config's `sim`, `robot`, `tracker` and `tool` sections; the KRC sends RSI to
  /// 127.0.0.1:`rsi_port` (the daemon's bound RSI port).
  static SimCellSettings from_config(const daemon::Config& config, std::uint16_t rsi_port);
};

/// Runs the simulated KRC (SimKrc: RSI to the daemon, EKI on loopback) and the simulated NDI
/// tracker (TrackerSimServer on loopback TCP) in the daemon's process, the tracker observing the
/// KRC's true motion through KrcTruthAdapter on the KRC's simulated clock.
///
/// The KRC's TOOL_DATA are the identity, so its RIst and its true TCP are flange poses; the
/// robot's tracker tool is observed at T_tracker_robot * T_robot_flange(t) * p_flange_marker.
///
/// Time: SimClock runs time_scale simulated seconds per host second from the KRC's start;
/// to_sim_s() maps host steady-clock µs to it exactly as the KRC and the tracker do.
class SimCellHost {
 public:
  explicit SimCellHost(SimCellSettings settings);
  ~SimCellHost();
  SimCellHost(const SimCellHost&) = delete;
  SimCellHost& operator=(const SimCellHost&) = delete;

  /// Starts the KRC, then the tracker, and the RSI watchdog. Throws std::runtime_error.
  void start();
  /// Stops the tracker first (its thread reads the KRC's truth), then the KRC. Idempotent.
  void stop();

  [[nodiscard]] const SimCellSettings& settings() const { return settings_; }
  [[nodiscard]] bool krc_enabled() const { return settings_.krc_enabled; }
  [[nodiscard]] bool tracker_enabled() const { return settings_.tracker_enabled; }
  [[nodiscard]] double time_scale() const { return settings_.krc.time_scale; }
  /// 0 when the device is not simulated.
  [[nodiscard]] std::uint16_t eki_port() const;
  [[nodiscard]] std::uint16_t tracker_port() const;

  /// Host steady-clock µs -> the KRC's simulated seconds (throws std::logic_error without KRC).
  [[nodiscard]] double to_sim_s(std::int64_t t_host_us) const;
  /// The truth at a host time; nullopt outside the KRC's kept history (the last 60 simulated s)
  /// or in the future. A past time the motion thread has not simulated yet (it lags the clock by
  /// about one step) is waited for, at most `max_wait_s` host seconds.
  [[nodiscard]] std::optional<SimTruthAt> truth_at_host(std::int64_t t_host_us,
                                                        double max_wait_s = 0.05) const;
  [[nodiscard]] const sim_krc::GroundTruth& ground_truth() const;

  /// Faults (sim.fault).
  void inject_tracker(const sim_tracker::SimFault& fault);
  void drop_eki();

  [[nodiscard]] std::uint64_t rsi_restarts() const;
  /// Thread-safe view of the RSI sender (SimKrc::rsi() itself is replaced by a restart and must
  /// only be used by the watchdog).
  [[nodiscard]] SimRsiSnapshot rsi_snapshot() const;
  /// The KRC (nullptr when not simulated) and the tracker server (nullptr when not simulated).
  /// Do not call krc()->rsi() or krc()->restart_rsi() while the host runs (the watchdog owns RSI).
  [[nodiscard]] sim_krc::SimKrc* krc();
  [[nodiscard]] sim_tracker::TrackerSimServer* tracker();

 private:
  struct Impl;
  SimCellSettings settings_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cellbench::cell
