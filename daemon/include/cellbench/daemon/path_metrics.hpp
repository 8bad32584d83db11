#pragma once

#include <array>
#include <nlohmann/json_fwd.hpp>
#include <vector>

#include "cellbench/daemon/cell_calibration.hpp"
#include "cellbench/daemon/robot_port.hpp"
#include "cellbench/daemon/tracker_port.hpp"

namespace cellbench::daemon {

/// Path-error metrics of one motion, from the streams recorded while the robot moved.
/// The commanded path is the straight segment from `start_robot_mm` to `end_robot_mm` (marker
/// positions, base frame; LIN moves). Tracker frames are shifted by `latency_s` (tracker time =
/// robot time + latency) before they are compared with the robot stream; invisible frames are
/// skipped.
///
/// Result: {"samples":visible tracker frames, "vs_command":{"max_mm","rms_mm","mean_mm","samples"},
/// "vs_robot":{"max_mm","rms_mm","mean_mm","samples"}, "length_mm":.., "duration_s": span of the
/// robot stream (host s), "latency_s"}; vs_command is the distance of each tracker-derived point
/// (calibration applied) from the commanded segment, vs_robot the distance from the
/// robot-reported marker position (RIst with the calibrated tool) linearly interpolated at the
/// same robot time (frames outside the robot stream or across a gap of more than 10 robot
/// periods are not compared). Statistics are null when there is no sample. Throws
/// std::invalid_argument for a non-finite latency or segment.
[[nodiscard]] nlohmann::json path_metrics(const CellCalibration& calibration,
                                          const std::array<double, 3>& start_robot_mm,
                                          const std::array<double, 3>& end_robot_mm,
                                          const std::vector<RobotObservation>& robot,
                                          const std::vector<TrackerObservation>& tracker,
                                          double latency_s);

}  // namespace cellbench::daemon
