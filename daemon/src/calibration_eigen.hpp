#pragma once
// Private helpers: CellCalibration and the daemon's std::array poses <-> Eigen (through the calib
// library's one KUKA A, B, C convention).

#include <Eigen/Geometry>
#include <array>

#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/daemon/cell_calibration.hpp"

namespace cellbench::daemon::detail {

inline Eigen::Vector3d vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }
inline std::array<double, 3> arr(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// X Y Z mm, A B C deg -> T_robot_flange.
inline Eigen::Isometry3d flange_pose(const std::array<double, 6>& p) {
  return calib::pose_from_kuka_xyzabc(p[0], p[1], p[2], p[3], p[4], p[5]);
}

inline Eigen::Quaterniond quat(const std::array<double, 4>& q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

inline std::array<double, 4> quat_arr(Eigen::Quaterniond q) {
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return {q.w(), q.x(), q.y(), q.z()};
}

/// p_tracker = T_tracker_robot * p_robot.
inline Eigen::Isometry3d T_tracker_robot(const CellCalibration& c) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = quat(c.q_tracker_robot).toRotationMatrix();
  T.translation() = vec(c.t_tracker_robot_mm);
  return T;
}

}  // namespace cellbench::daemon::detail
