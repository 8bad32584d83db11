#include "cellbench/iso9283/orientation.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace cellbench::iso9283 {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

}  // namespace

Eigen::Matrix3d rotation_from_kuka_abc_deg(const Eigen::Vector3d& abc_deg) {
  const Eigen::Vector3d r = abc_deg / kDegPerRad;
  return (Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d kuka_abc_deg_from_rotation(const Eigen::Matrix3d& R) {
  // R = Rz(A) Ry(B) Rx(C): R(2,0) = -sin B, R(1,0)/R(0,0) = tan A, R(2,1)/R(2,2) = tan C.
  const double b = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  double a = 0.0;
  double c = 0.0;
  if (std::hypot(R(0, 0), R(1, 0)) > 1e-12) {
    a = std::atan2(R(1, 0), R(0, 0));
    c = std::atan2(R(2, 1), R(2, 2));
  } else {  // gimbal lock: only A -/+ C is defined; put it all in A
    a = std::atan2(-R(0, 1), R(1, 1));
  }
  return Eigen::Vector3d(a, b, c) * kDegPerRad;
}

Eigen::Vector3d orientation_deviation_deg(const Eigen::Matrix3d& R_attained,
                                          const Eigen::Matrix3d& R_command,
                                          OrientationFrame frame) {
  const Eigen::Matrix3d E = frame == OrientationFrame::kBase
                                ? Eigen::Matrix3d(R_attained * R_command.transpose())
                                : Eigen::Matrix3d(R_command.transpose() * R_attained);
  const Eigen::AngleAxisd aa(E);
  return aa.axis() * aa.angle() * kDegPerRad;
}

std::string describe(OrientationFrame frame) {
  return frame == OrientationFrame::kBase
             ? "a,b,c = rotation vector of R_attained*R_command^T in deg, about base X,Y,Z"
             : "a,b,c = rotation vector of R_command^T*R_attained in deg, about commanded tool "
               "X,Y,Z";
}

}  // namespace cellbench::iso9283
