#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cellbench::calib {

/// KUKA's A, B, C angles (degrees): R = Rz(A) * Ry(B) * Rx(C), i.e. intrinsic Z-Y'-X'' (A about Z,
/// then B about the new Y, then C about the newest X). The one place this convention lives; the
/// drivers and the CLI convert through it.
[[nodiscard]] Eigen::Matrix3d rotation_from_kuka_abc_deg(double a_deg, double b_deg, double c_deg);

/// Inverse of rotation_from_kuka_abc_deg: (A, B, C) in degrees with B in [-90, 90] and A, C in
/// (-180, 180]. At the singularity |B| = 90 deg only A - C (B > 0) or A + C (B < 0) is defined;
/// then C = 0 is returned.
[[nodiscard]] Eigen::Vector3d kuka_abc_deg_from_rotation(const Eigen::Matrix3d& R);

/// A KUKA frame {X, Y, Z (mm), A, B, C (deg)} as a rigid transform, e.g. T_robot_flange from
/// $POS_ACT.
[[nodiscard]] Eigen::Isometry3d pose_from_kuka_xyzabc(double x_mm, double y_mm, double z_mm,
                                                      double a_deg, double b_deg, double c_deg);

}  // namespace cellbench::calib
