#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <span>
#include <vector>

namespace cellbench::calib {

/// Tool (TCP) offset in the flange frame found with a known base registration (seed paper eq. 8).
struct ToolCalibrationResult {
  /// Tool point in the flange frame (mm).
  Eigen::Vector3d p_flange_tool_mm = Eigen::Vector3d::Zero();
  /// Tool orientation in the flange frame; set only when the target is 6-DoF.
  std::optional<Eigen::Matrix3d> R_flange_tool;
  /// |p_tracker_i - T_tracker_robot * T_robot_flange_i * p_flange_tool| per pose (mm), input order.
  std::vector<double> residuals_mm;
  /// The same residuals as vectors in the tracker frame (mm): structure in them shows mount slip or
  /// robot absolute error.
  std::vector<Eigen::Vector3d> residual_vectors_mm;
  /// Rotation residual per pose (deg): angle of R_flange_tool^T * R_flange_tool_i; 6-DoF only.
  std::vector<double> rotation_residuals_deg;
  double rms_mm = 0.0;
  double max_mm = 0.0;
  /// Per-axis noise estimate sqrt(SSE / (3N - 3)) (mm); 0 for N = 1.
  double sigma_mm = 0.0;
  /// 1-sigma of each p_flange_tool component from sigma_mm (mm). Ignores the base error, which
  /// acts as a bias common to all poses: prefer the joint solve where the base is not exact.
  Eigen::Vector3d std_p_flange_tool_mm = Eigen::Vector3d::Zero();
};

/// Least-squares tool offset with the base known: p_tracker_i = T_tracker_robot (R_i t + p_i).
/// Closed form t = (1/N) sum_i R_i^T (T_tracker_robot^-1 p_tracker_i - p_i), exact for orthonormal
/// R_i. `T_robot_flange` are the robot-reported flange poses, `p_tracker_mm` the tracker's
/// measurement of the tool point (3xN). Throws CalibError (kInvalidInput) on an empty set,
/// mismatched counts or non-finite values.
[[nodiscard]] ToolCalibrationResult calibrate_tool(
    std::span<const Eigen::Isometry3d> T_robot_flange,
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
    const Eigen::Isometry3d& T_tracker_robot);

/// As calibrate_tool, and with a 6-DoF target (the tracker also reports the target orientation
/// R_tracker_target_i) the tool rotation: the chordal L2 mean of R_i^T R_b^T R_tracker_target_i,
/// projected onto SO(3) by SVD. Throws CalibError on mismatched counts.
[[nodiscard]] ToolCalibrationResult calibrate_tool_6dof(
    std::span<const Eigen::Isometry3d> T_robot_flange,
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
    std::span<const Eigen::Quaterniond> q_tracker_target, const Eigen::Isometry3d& T_tracker_robot);

}  // namespace cellbench::calib
