#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <vector>

namespace cellbench::calib {

struct JointCalibrationOptions {
  /// Alternation passes (Horn for the base, closed form for the tool) that build the start point.
  int alternation_iterations = 10;
  /// Levenberg-Marquardt iterations after the alternation.
  int max_iterations = 50;
  /// Converged when the last step moves no tool point by more than this (mm).
  double step_tolerance_mm = 1e-9;
  /// The pose set is unidentifiable when the smallest singular value of the column-scaled
  /// Jacobian is below this fraction of the largest (rotation columns scaled by the spread radius,
  /// so all columns are in mm). Exact degeneracies give ~1e-15.
  double min_relative_singular_value = 1e-6;
};

/// Joint estimate of the base registration and the tool offset (single LED, position only).
struct JointCalibrationResult {
  /// p_tracker = T_tracker_robot * p_robot.
  Eigen::Isometry3d T_tracker_robot = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond q_tracker_robot = Eigen::Quaterniond::Identity();  ///< w >= 0
  /// LED position in the flange frame (mm).
  Eigen::Vector3d p_flange_tool_mm = Eigen::Vector3d::Zero();
  /// Covariance sigma^2 (J^T W J)^-1 of the 9 parameters in this order: rotation of
  /// T_tracker_robot as a left perturbation R <- Exp(d) R (rad), its translation (mm),
  /// p_flange_tool (mm).
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Vector3d std_rotation_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_translation_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_p_flange_tool_mm = Eigen::Vector3d::Zero();
  /// |p_tracker_i - T_tracker_robot * T_robot_flange_i * p_flange_tool| per pose (mm).
  std::vector<double> residuals_mm;
  std::vector<Eigen::Vector3d> residual_vectors_mm;  ///< tracker frame (mm)
  double rms_mm = 0.0;                               ///< weighted
  double max_mm = 0.0;
  /// Per-axis noise estimate sqrt(sum w |r|^2 / (3N - 9)) (mm).
  double sigma_mm = 0.0;
  /// sigma_min / sigma_max of the column-scaled Jacobian (1 = perfectly conditioned).
  double relative_singular_value = 0.0;
  int iterations = 0;  ///< LM iterations used
};

/// Solves p_tracker_i = R_b (R_i t + p_i) + t_b for T_tracker_robot = (R_b, t_b) and the tool
/// offset t = p_flange_tool, by alternation (start t = 0) and then Levenberg-Marquardt on
/// SO(3) x R^3 x R^3 with weights w_i (empty = all 1).
///
/// Throws CalibError: kInvalidInput for fewer than 4 poses, mismatched counts, NaN/Inf or bad
/// weights; kUnidentifiable when the pose set leaves a parameter undetermined (pure translations:
/// the tool offset cannot be told from the base translation; rotations about one flange axis: the
/// tool offset along that axis), naming the undetermined direction; kDegenerate when the points
/// do not span a plane.
[[nodiscard]] JointCalibrationResult calibrate_joint(
    std::span<const Eigen::Isometry3d> T_robot_flange,
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
    const Eigen::Ref<const Eigen::VectorXd>& weights = Eigen::VectorXd(),
    const JointCalibrationOptions& options = {});

}  // namespace cellbench::calib
