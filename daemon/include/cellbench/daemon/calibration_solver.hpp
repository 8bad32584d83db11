#pragma once

#include <array>
#include <nlohmann/json.hpp>  // CalibrationOutcome holds a json by value
#include <optional>
#include <string>
#include <vector>

#include "cellbench/daemon/cell_calibration.hpp"
#include "cellbench/daemon/stationary_measurement.hpp"

namespace cellbench::daemon {

enum class CalibrationKind { kBase, kTool, kJoint };

struct CalibrationRequest {
  CalibrationKind kind = CalibrationKind::kJoint;
  std::vector<StationaryMeasurement> measurements;
  /// base: the marker offset assumed known (config tool.p_flange_tool_mm or the last calibration).
  std::array<double, 3> p_flange_tool_mm{};
  /// tool: the base registration assumed known (required for kTool).
  std::optional<CellCalibration> base;
  bool robust = false;  ///< robust base registration (outliers rejected and listed)
  std::array<double, 3> cube_centre_robot_mm{};  ///< where the TRE is predicted
};

struct CalibrationOutcome {
  CellCalibration calibration;  ///< the new calibration (id unset)
  /// Everything stored with it: calibration.to_json() plus "kind", "poses", "robust",
  /// "cube_centre_robot_mm", per-pose "residuals" ([{label, index, residual_mm, r_tracker_mm:[..],
  /// rejected}], tracker frame, against the final fit, every pose), "max_mm" (inliers),
  /// "sigma_mm" (per-axis noise estimate of the fit), "rejected" ([{label, index, residual_mm,
  /// sigmas, reason}], empty unless robust), "tool_estimated", "covariance" (6x6 base, 9x9 joint;
  /// "covariance_order" names the parameters), joint: "relative_singular_value", "iterations";
  /// base: "eigen_gap", "scale_ratio"; tool: "base_calibration_id".
  nlohmann::json result;
};

/// Solves a base, tool or joint calibration from stationary measurements (robot-reported flange
/// poses `pose_robot`, tracker means `p_tracker_mm`) with the calib library:
/// - kBase: marker = flange * p_flange_tool_mm (given), register_points or, robust,
///   register_points_robust; std from registration_covariance with the fit's sigma, tre_mm the
///   Fitzpatrick-West-Maurer TRE at cube_centre_robot_mm; std_p_flange_tool_mm stays 0 (not
///   estimated).
/// - kTool: calibrate_tool with `base`'s registration; the registration, its std and tre_mm are
///   the base's. `robust` does not apply.
/// - kJoint: calibrate_joint; std from its covariance, tre_mm = sqrt(trace) of the mapped-point
///   covariance (rotation + translation block) at cube_centre_robot_mm. Robust: gross outliers
///   from a robust base registration with the given p_flange_tool_mm, then the joint fit on the
///   inliers, every pose re-decided against it (cut 4.03 sigma of the joint fit, as the robust
///   registration's) until the inlier set is stable (at most 10 passes).
/// Throws calib::CalibError (unidentifiable pose sets, too few poses, bad values) and
/// std::invalid_argument (kTool without `base`).
[[nodiscard]] CalibrationOutcome solve_calibration(const CalibrationRequest& request);

std::string to_string(CalibrationKind kind);
std::optional<CalibrationKind> calibration_kind_from_string(const std::string& name);

}  // namespace cellbench::daemon
