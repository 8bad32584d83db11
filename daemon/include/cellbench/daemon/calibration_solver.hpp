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
  /// Everything stored with it: calibration.to_json() plus "kind", "poses", per-pose "residuals"
  /// ([{label, residual_mm, r_tracker_mm:[..]}]), "max_mm", "sigma_mm",
  /// "relative_singular_value", "rejected" (robust), and "covariance" where available.
  nlohmann::json result;
};

/// Solves a base, tool or joint calibration from stationary measurements with the calib library
/// (register_points / robust_registration, calibrate_tool, calibrate_joint,
/// registration_uncertainty). Throws calib::CalibError (unidentifiable pose sets, too few poses)
/// and std::invalid_argument (kTool without `base`).
[[nodiscard]] CalibrationOutcome solve_calibration(const CalibrationRequest& request);

std::string to_string(CalibrationKind kind);
std::optional<CalibrationKind> calibration_kind_from_string(const std::string& name);

}  // namespace cellbench::daemon
