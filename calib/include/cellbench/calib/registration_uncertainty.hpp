#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace cellbench::calib {

/// First-order covariance of a rigid registration p_tracker = R p_robot + t fitted by least squares
/// to tracker points with isotropic noise sigma per axis (exact robot points). Parameters:
/// rotation as a left perturbation R <- Exp(d) R (rad) and the translation t (mm).
struct RegistrationCovariance {
  double sigma_mm = 0.0;
  /// 6x6, order (d, t).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// Rotation block sigma^2 (tr(C) I - C)^-1 with C the centred scatter in the tracker frame.
  Eigen::Matrix3d rotation_rad2 = Eigen::Matrix3d::Zero();
  /// Translation block (of t itself, i.e. at the tracker origin, including the lever arm).
  Eigen::Matrix3d translation_mm2 = Eigen::Matrix3d::Zero();
  /// Covariance of the mapped robot centroid: sigma^2 / sum(w) I, uncorrelated with the rotation.
  Eigen::Matrix3d centroid_mm2 = Eigen::Matrix3d::Zero();
};

/// Covariance for a registration of `p_robot_mm` (3xN) with transform T and per-axis noise
/// `sigma_mm` (weights empty = all 1; with weights, sigma is the noise of a unit-weight pair).
/// Throws CalibError for fewer than 3 pairs or a singular (collinear) geometry.
[[nodiscard]] RegistrationCovariance registration_covariance(
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm, const Eigen::Isometry3d& T_tracker_robot,
    double sigma_mm, const Eigen::Ref<const Eigen::VectorXd>& weights = Eigen::VectorXd());

/// The per-axis noise estimate from a fit's residual sum: sqrt(SSE / (3N - 6)).
[[nodiscard]] double sigma_from_residuals_mm(double sse_mm2, std::size_t n);

/// 3x3 covariance (tracker frame, mm^2) of T * p_robot at one robot point, by propagating `cov`.
[[nodiscard]] Eigen::Matrix3d mapped_point_covariance(const RegistrationCovariance& cov,
                                                      const Eigen::Isometry3d& T_tracker_robot,
                                                      const Eigen::Vector3d& p_robot_mm);

/// Fitzpatrick-West-Maurer (1998, eq. 46) expected RMS target registration error (mm) at each
/// target (robot frame, 3xM) for fiducials `p_robot_mm` (3xN) and RMS fiducial localisation error
/// `fle_rms_mm` (= sqrt(3) sigma for isotropic per-axis sigma):
///   TRE^2(r) = FLE^2 / N * (1 + 1/3 sum_k d_k^2 / f_k^2),
/// d_k the distance of r from principal axis k of the fiducials, f_k the RMS fiducial distance
/// from that axis. Throws CalibError for fewer than 3 fiducials or collinear ones.
[[nodiscard]] std::vector<double> predicted_tre_mm(
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm, double fle_rms_mm,
    const Eigen::Ref<const Eigen::Matrix3Xd>& targets_robot_mm);

/// Error of a registration at held-out pairs it was not fitted on.
struct HoldOutValidation {
  std::vector<double> errors_mm;  ///< |p_tracker_i - T p_robot_i| per held-out pair
  double rms_mm = 0.0;
  double mean_mm = 0.0;
  double max_mm = 0.0;
};

/// Throws CalibError on mismatched or empty sets.
[[nodiscard]] HoldOutValidation validate_held_out(
    const Eigen::Isometry3d& T_tracker_robot, const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm);

}  // namespace cellbench::calib
