#include "cellbench/calib/kuka_abc.hpp"

#include <cmath>
#include <numbers>

namespace cellbench::calib {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

}  // namespace

Eigen::Matrix3d rotation_from_kuka_abc_deg(double a_deg, double b_deg, double c_deg) {
  return (Eigen::AngleAxisd(a_deg * kDegToRad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(b_deg * kDegToRad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(c_deg * kDegToRad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d kuka_abc_deg_from_rotation(const Eigen::Matrix3d& R) {
  // R(2,0) = -sin B; cos B >= 0 by the choice B in [-90, 90].
  const double cos_b = std::hypot(R(0, 0), R(1, 0));
  const double b = std::atan2(-R(2, 0), cos_b);
  double a = 0.0;
  double c = 0.0;
  if (cos_b > 1e-12) {
    a = std::atan2(R(1, 0), R(0, 0));
    c = std::atan2(R(2, 1), R(2, 2));
  } else {
    // Gimbal lock: with C = 0, R(0,1) = -sin A and R(1,1) = cos A for both signs of B.
    a = std::atan2(-R(0, 1), R(1, 1));
  }
  return {a * kRadToDeg, b * kRadToDeg, c * kRadToDeg};
}

Eigen::Isometry3d pose_from_kuka_xyzabc(double x_mm, double y_mm, double z_mm, double a_deg,
                                        double b_deg, double c_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_kuka_abc_deg(a_deg, b_deg, c_deg);
  T.translation() = Eigen::Vector3d(x_mm, y_mm, z_mm);
  return T;
}

}  // namespace cellbench::calib
