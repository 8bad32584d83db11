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
  int samples = 0;         ///< visible tracker frames used
  double overlap_s = 0.0;  ///< overlapping duration of the two streams (host s)
};

/// Estimates the latency from a motion (both streams over the same interval; the robot must move)
/// with calib::time_alignment on the speed profiles of the robot-reported marker (RIst with the
/// calibrated tool) and the tracker's raw marker positions (speeds do not depend on the frame).
/// Invisible frames are skipped. nullopt when the motion is too short, rests or moves at constant
/// speed, the peak sits on the edge of the +-max_lag_s window, or the peak is below `min_peak`.
[[nodiscard]] std::optional<LatencyEstimate> estimate_latency(
    const CellCalibration& calibration, const std::vector<RobotObservation>& robot,
    const std::vector<TrackerObservation>& tracker, double max_lag_s = 0.2, double min_peak = 0.8);

}  // namespace cellbench::daemon
