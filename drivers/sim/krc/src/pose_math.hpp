#pragma once
// Private helpers: KUKA XYZABC <-> Eigen isometry (R = Rz(A) Ry(B) Rx(C), degrees).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "cellbench/kuka/kuka_pose.hpp"

namespace cellbench::sim_krc::detail {

constexpr double kDegToRad = M_PI / 180.0;

inline Eigen::Isometry3d to_iso(const kuka::KukaPose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(p.a_deg * kDegToRad, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(p.b_deg * kDegToRad, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(p.c_deg * kDegToRad, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.x_mm, p.y_mm, p.z_mm);
  return T;
}

inline kuka::KukaPose to_pose(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  kuka::KukaPose p;
  p.x_mm = T.translation().x();
  p.y_mm = T.translation().y();
  p.z_mm = T.translation().z();
  const double sb = std::clamp(-R(2, 0), -1.0, 1.0);
  p.b_deg = std::asin(sb) / kDegToRad;
  if (std::abs(sb) < 1.0 - 1e-12) {
    p.a_deg = std::atan2(R(1, 0), R(0, 0)) / kDegToRad;
    p.c_deg = std::atan2(R(2, 1), R(2, 2)) / kDegToRad;
  } else {  // gimbal lock: put the whole rotation about z into A
    p.a_deg = std::atan2(-R(0, 1), R(1, 1)) / kDegToRad;
    p.c_deg = 0.0;
  }
  return p;
}

}  // namespace cellbench::sim_krc::detail
