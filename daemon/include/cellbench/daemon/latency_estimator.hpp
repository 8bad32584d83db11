#pragma once

#include <optional>
#include <vector>

#include "cellbench/daemon/cell_calibration.hpp"
#include "cellbench/daemon/robot_port.hpp"
#include "cellbench/daemon/tracker_port.hpp"

namespace cellbench::daemon {

/// A latency estimate between the robot and tracker streams.
struct LatencyEstimate {
  double latency_s = 0.0;  ///< tracker time - robot time of the same physical instant
  double peak = 0.0;       ///< normalised cross-correlation at the peak (quality, 0..1)
  int samples = 0;
};

/// Estimates the latency from a motion (both streams over the same interval; the robot must move)
/// with calib::time_alignment on the speed profiles. nullopt when the motion is too short or too
/// slow to tell (peak below `min_peak`).
[[nodiscard]] std::optional<LatencyEstimate> estimate_latency(
    const CellCalibration& calibration, const std::vector<RobotObservation>& robot,
    const std::vector<TrackerObservation>& tracker, double max_lag_s = 0.2,
    double min_peak = 0.8);

}  // namespace cellbench::daemon
