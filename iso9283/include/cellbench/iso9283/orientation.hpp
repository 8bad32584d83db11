#pragma once

#include <Eigen/Core>
#include <string>

namespace cellbench::iso9283 {

/// The frame in which orientation deviations are expressed.
enum class OrientationFrame {
  /// Rotation vector of R_attained * R_command^T: components about the base X, Y, Z axes (default,
  /// the convention).
  kBase,
  /// Rotation vector of R_command^T * R_attained: components about the commanded tool axes.
  kTool,
};

/// KUKA A, B, C (degrees) to a rotation matrix: R = Rz(A) * Ry(B) * Rx(C).
///
/// Kept inside iso9283 on purpose: the library must not depend on calib, which has its own helper.
[[nodiscard]] Eigen::Matrix3d rotation_from_kuka_abc_deg(const Eigen::Vector3d& abc_deg);

/// Inverse of rotation_from_kuka_abc_deg: A, C in (-180, 180], B in [-90, 90].
[[nodiscard]] Eigen::Vector3d kuka_abc_deg_from_rotation(const Eigen::Matrix3d& R);

/// The orientation deviation (a, b, c) in degrees: the rotation vector (axis * angle, angle in
/// [0, 180]) of the error rotation in the chosen frame. Wrap-around (A = 179 vs -179) is handled by
/// construction: the error rotation is formed before any angle is extracted.
[[nodiscard]] Eigen::Vector3d orientation_deviation_deg(
    const Eigen::Matrix3d& R_attained, const Eigen::Matrix3d& R_command,
    OrientationFrame frame = OrientationFrame::kBase);

/// A one-line statement of the convention, printed in every result ("conventions").
[[nodiscard]] std::string describe(OrientationFrame frame);

}  // namespace cellbench::iso9283
