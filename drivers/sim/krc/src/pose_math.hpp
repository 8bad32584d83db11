#pragma once
// Private helpers: KUKA XYZABC <-> Eigen isometry (R = Rz(A) Ry(B) Rx(C), degrees), on top of the
// one conversion of the project (cellbench::calib, kuka_abc.hpp).

#include <Eigen/Geometry>
#include <numbers>

#include "cellbench/calib/kuka_abc.hpp"
#include "cellbench/kuka/kuka_pose.hpp"

namespace cellbench::sim_krc::detail {

constexpr double kDegToRad = std::numbers::pi / 180.0;

inline Eigen::Isometry3d to_iso(const kuka::KukaPose& p) {
  return calib::pose_from_kuka_xyzabc(p.x_mm, p.y_mm, p.z_mm, p.a_deg, p.b_deg, p.c_deg);
}

inline kuka::KukaPose to_pose(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d abc = calib::kuka_abc_deg_from_rotation(T.linear());
  return {T.translation().x(), T.translation().y(), T.translation().z(), abc.x(), abc.y(), abc.z()};
}

}  // namespace cellbench::sim_krc::detail
