#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

namespace cellbench::calib {

/// Rigid transform between two frames from corresponding points, without per-pair residuals.
struct RigidEstimate {
  /// p_tracker = T_tracker_robot * p_robot (R = linear(), t = translation()).
  Eigen::Isometry3d T_tracker_robot = Eigen::Isometry3d::Identity();
  /// Unit quaternion of the rotation, w >= 0.
  Eigen::Quaterniond q_tracker_robot = Eigen::Quaterniond::Identity();
  std::size_t n = 0;
  double weight_sum = 0.0;
  /// Weighted sum of squared residuals (mm^2), from the eigenvalue (no second pass over the
  /// points).
  double sse_mm2 = 0.0;
  /// Weighted RMS residual (mm) = sqrt(sse / weight_sum).
  double rms_mm = 0.0;
  /// Relative gap (l1 - l2) / |l1| between the two largest eigenvalues of Horn's N matrix; small
  /// means the rotation is poorly determined.
  double eigen_gap = 0.0;
  /// Horn's symmetric scale sqrt(sum w|y'|^2 / sum w|x'|^2); far from 1 means a unit or scale
  /// error.
  double scale_ratio = 1.0;
  /// Eigenvalues of the weighted, centred source (robot) scatter, descending (mm^2 per unit
  /// weight).
  Eigen::Vector3d source_spread_mm2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid_robot_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid_tracker_mm = Eigen::Vector3d::Zero();
};

/// RigidEstimate plus the residual of every pair.
struct RegistrationResult : RigidEstimate {
  /// |p_tracker_i - T_tracker_robot * p_robot_i| per pair (mm), in input order.
  std::vector<double> residuals_mm;
  /// Largest residual (mm).
  double max_mm = 0.0;
};

/// Options shared by the registration entry points.
struct RegistrationOptions {
  /// Points are collinear when the second-largest eigenvalue of the source scatter is below this
  /// fraction of the largest (the rotation about their common line is then undetermined).
  double collinear_tolerance = 1e-10;
};

/// Weighted Horn (1987) closed form: minimises sum_i w_i |p_tracker_i - (R p_robot_i + t)|^2.
///
/// Points are 3xN, one pair per column (mm). `weights` is either empty (all 1) or N positive
/// values. One streaming pass accumulates the weighted sums about a reference point (the first
/// pair), so coordinates of several metres keep micrometre resolution; then one 4x4 symmetric
/// eigenproblem. Coplanar points are valid. Throws CalibError on fewer than 3 pairs, mismatched
/// counts, NaN/Inf, non-positive weights, and coincident or collinear robot points.
[[nodiscard]] RigidEstimate estimate_rigid_transform(
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
    const Eigen::Ref<const Eigen::VectorXd>& weights = Eigen::VectorXd(),
    const RegistrationOptions& options = {});

/// estimate_rigid_transform plus per-pair residuals, RMS and max (a second pass over the points).
[[nodiscard]] RegistrationResult register_points(
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
    const Eigen::Ref<const Eigen::VectorXd>& weights = Eigen::VectorXd(),
    const RegistrationOptions& options = {});

/// Per-pair residual norms |p_tracker_i - T * p_robot_i| (mm).
[[nodiscard]] std::vector<double> residuals_mm(
    const Eigen::Isometry3d& T_tracker_robot, const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm);

}  // namespace cellbench::calib
