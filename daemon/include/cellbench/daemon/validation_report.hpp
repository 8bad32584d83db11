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
///
/// Result: {"poses":[{label, error_mm:[dx,dy,dz], error_norm_mm}], "per_axis":{"mean_mm":[..],
/// "max_abs_mm":[..], "rms_mm":[..]}, "max_norm_mm":.., "path":{"samples":n, "max_abs_mm":[..],
/// "rms_mm":[..], "closure_mm": |end - start| of the tracker-derived path} (path only when given),
/// "within_mm": tolerance, "pass": bool}
[[nodiscard]] nlohmann::json validation_report(
    const CellCalibration& calibration, const std::vector<StationaryMeasurement>& held_out,
    const std::vector<RobotObservation>& path_robot,
    const std::vector<TrackerObservation>& path_tracker, double latency_s, double tolerance_mm);

}  // namespace cellbench::daemon
