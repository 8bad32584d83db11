#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace cellbench::daemon {

/// One stationary measurement: the robot held still at a commanded pose, both streams averaged
/// over the measurement window after stabilisation. Produced by the run orchestrator, consumed by
/// the calibration solver, the validation report, the online monitor and the ISO 9283 analysis.
struct StationaryMeasurement {
  std::string label;  ///< pose name ("P3", "cal07", "val02", ...)
  int index = 0;      ///< pose index in its program
  int cycle = 0;      ///< cycle number (1-based) for ISO 9283 programs, 0 otherwise
  std::int64_t t_host_us = 0;  ///< middle of the averaging window (host monotonic µs)
  /// The commanded flange pose (X Y Z mm, A B C deg, robot base frame).
  std::array<double, 6> pose_cmd_robot{};
  /// Mean robot-reported flange pose (RIst) over the window (base frame).
  std::array<double, 6> pose_robot{};
  /// Mean marker position over the window (tracker frame, mm), and its per-axis sample SD.
  std::array<double, 3> p_tracker_mm{};
  std::array<double, 3> sd_tracker_mm{};
  int tracker_frames = 0;  ///< frames averaged
  int robot_states = 0;    ///< RSI states averaged
  double settle_s = 0.0;   ///< time from arrival to stabilisation (program seconds)
};

}  // namespace cellbench::daemon
