#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "cellbench/sim_tracker/truth_source.hpp"

namespace cellbench::sim_tracker {

/// One tool (port handle) the simulated tracker can see.
struct SimTool {
  std::uint8_t handle = 0x0A;
  /// True: a marker target on the robot, observed at T_tracker_robot * T_robot_tcp(t) *
  /// T_tcp_target. False: a static reference at T_tracker_target.
  bool on_robot = true;
  Pose T_tcp_target;      ///< target offset on the TCP (on_robot)
  Pose T_tracker_target;  ///< fixed pose in the tracker frame (static tools)
  /// Wireless/passive tool: only appears after PHRQ + PVWR of its definition.
  bool needs_rom = false;
  /// Periodic occlusion: MISSING for `occlusion_duration_s` every `occlusion_period_s` (0: never),
  /// starting at `occlusion_phase_s`.
  double occlusion_period_s = 0.0;
  double occlusion_duration_s = 0.0;
  double occlusion_phase_s = 0.0;
};

/// The characterised measurement volume, an axis-aligned box in tracker coordinates (mm). A
/// real Polaris volume is a pyramid; a box keeps the out-of-volume rule easy to script.
struct SimVolume {
  std::array<double, 3> min_mm{-1000.0, -1000.0, -3000.0};
  std::array<double, 3> max_mm{1000.0, 1000.0, -500.0};
  [[nodiscard]] bool contains(const std::array<double, 3>& p_mm) const {
    for (std::size_t i = 0; i < 3; ++i) {
      if (p_mm[i] < min_mm[i] || p_mm[i] > max_mm[i]) return false;
    }
    return true;
  }
};

struct SimTrackerConfig {
  std::uint64_t seed = 1;
  double noise_mm = 0.01;         ///< σ of the Gaussian position noise per axis
  double rms_mm = 0.08;           ///< reported RMS fit error
  double frame_rate_hz = 60.0;    ///< frame counter rate
  double latency_ms = 0.0;        ///< delay between a TX/BX command and its reply
  std::uint32_t frame_start = 0;  ///< frame counter at t = 0 (set near 2^32 to test the wrap)
  Pose T_tracker_robot;           ///< ground-truth base transform
  std::vector<SimTool> tools{SimTool{}};
  SimVolume volume;
  std::vector<std::array<double, 3>> strays_mm;  ///< passive stray markers, tracker frame
};

}  // namespace cellbench::sim_tracker
