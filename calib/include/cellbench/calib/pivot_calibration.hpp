#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <vector>

namespace cellbench::calib {

struct PivotCalibrationOptions {
  /// Unidentifiable when sigma_min / sigma_max of the 3N x 6 system is below this (both blocks
  /// of [R_i  -I] are unitless, so no scaling is needed). A single rotation axis gives ~1e-16.
  double min_relative_singular_value = 1e-6;
};

/// Pivot calibration: the tool tip rests in a fixed point (a divot) while the flange is rotated
/// about it. Works for any moving/fixed frame pair (robot flange in the robot base, or a 6-DoF
/// tracker marker in the tracker frame).
struct PivotCalibrationResult {
  /// Tip in the moving (flange) frame (mm).
  Eigen::Vector3d p_flange_tool_mm = Eigen::Vector3d::Zero();
  /// The fixed pivot point in the reference (robot base) frame (mm).
  Eigen::Vector3d p_robot_pivot_mm = Eigen::Vector3d::Zero();
  /// |R_i t + p_i - pivot| per pose (mm): the spread of the per-pose tip positions.
  std::vector<double> residuals_mm;
  double rms_mm = 0.0;
  double max_mm = 0.0;
  /// sigma_min / sigma_max of [R_i  -I] stacked.
  double relative_singular_value = 0.0;
};

/// Solves [R_i  -I] [t; pivot] = -p_i in least squares (SVD). Throws CalibError: kInvalidInput for
/// fewer than 3 poses or bad values; kUnidentifiable when the orientations do not vary (rank 3) or
/// all rotations share one axis (rank 5), naming that axis.
[[nodiscard]] PivotCalibrationResult calibrate_pivot(
    std::span<const Eigen::Isometry3d> T_robot_flange, const PivotCalibrationOptions& options = {});

}  // namespace cellbench::calib
