#pragma once

#include <nlohmann/json_fwd.hpp>
#include <vector>

#include "cellbench/daemon/cell_calibration.hpp"
#include "cellbench/daemon/robot_port.hpp"
#include "cellbench/daemon/stationary_measurement.hpp"
#include "cellbench/daemon/tracker_port.hpp"

namespace cellbench::daemon {

/// The base-error check of the seed paper: for held-out stationary poses, and along a closed
/// path that returns to its start, the error between the tracker-derived robot-frame marker
/// position (calibration applied) and the robot-reported one (RIst with the calibrated tool).
/// Along the path, each visible tracker frame (stamp - latency_s = robot time) is compared with the
/// robot stream linearly interpolated at that time (no interpolation across gaps of more than 10
/// robot periods; such frames are not counted).
///
/// Result: {"poses":[{label, error_mm:[dx,dy,dz], error_norm_mm}], "per_axis":{"mean_mm":[..],
/// "max_abs_mm":[..], "rms_mm":[..]}, "max_norm_mm":.., "rms_norm_mm":.., "poses_pass":bool,
/// "path":{"samples":n compared, "tracker_frames", "robot_states", "mean_mm":[..],
/// "max_abs_mm":[..], "rms_mm":[..], "max_norm_mm", "closure_mm": |end - start| of the
/// tracker-derived path (null below 2 frames), "closure_robot_mm": the same for the robot-reported
/// path, "pass":bool, "problem" when nothing could be compared} (path only when given),
/// "latency_s", "within_mm": tolerance, "pass": every per-axis max_abs of the poses and of the path
/// (those given) <= tolerance}. Errors are tracker-derived minus robot-reported, base frame.
/// Throws std::invalid_argument when there is neither a held-out pose nor a path, or for a
/// non-positive tolerance or a non-finite latency.
[[nodiscard]] nlohmann::json validation_report(const CellCalibration& calibration,
                                               const std::vector<StationaryMeasurement>& held_out,
                                               const std::vector<RobotObservation>& path_robot,
                                               const std::vector<TrackerObservation>& path_tracker,
                                               double latency_s, double tolerance_mm);

}  // namespace cellbench::daemon
