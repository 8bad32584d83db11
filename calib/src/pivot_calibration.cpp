#include "cellbench/calib/pivot_calibration.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/pose_checks.hpp"

namespace cellbench::calib {

PivotCalibrationResult calibrate_pivot(std::span<const Eigen::Isometry3d> T_robot_flange,
                                       const PivotCalibrationOptions& options) {
  const auto n = static_cast<Eigen::Index>(T_robot_flange.size());
  // The pivot problem has no tracker points; validate the poses alone.
  check_pose_set(T_robot_flange, Eigen::Matrix3Xd::Zero(3, n), 3);

  // Centre the translations first so the system is well scaled however far the robot is from
  // its origin: with p_i = p_mean + d_i, the unknowns become [t; pivot - p_mean].
  Eigen::Vector3d p_mean = Eigen::Vector3d::Zero();
  for (const auto& F : T_robot_flange) p_mean += F.translation();
  p_mean /= static_cast<double>(n);

  Eigen::MatrixXd A(3 * n, 6);
  Eigen::VectorXd b(3 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Isometry3d& F = T_robot_flange[static_cast<std::size_t>(i)];
    A.block<3, 3>(3 * i, 0) = F.linear();
    A.block<3, 3>(3 * i, 3) = -Eigen::Matrix3d::Identity();
    b.segment<3>(3 * i) = -(F.translation() - p_mean);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();  // descending
  PivotCalibrationResult out;
  out.relative_singular_value = sv(5) / sv(0);
  if (out.relative_singular_value < options.min_relative_singular_value) {
    int nullity = 0;
    while (nullity < 6 && sv(5 - nullity) / sv(0) < options.min_relative_singular_value) ++nullity;
    std::ostringstream msg;
    msg.precision(3);
    msg << "pivot pose set is unidentifiable (" << nullity << " undetermined direction"
        << (nullity > 1 ? "s" : "") << "): ";
    if (nullity >= 3) {
      msg << "the flange orientation does not vary, so neither the tool offset nor the pivot "
             "point is determined; rotate the flange about the tip about at least two axes";
    } else {
      const Eigen::Vector3d axis = svd.matrixV().col(5).head<3>().normalized();
      msg << std::fixed << "all rotations share the flange axis (" << axis.x() << ", " << axis.y()
          << ", " << axis.z()
          << "), so the tool offset and the pivot along it are undetermined; add rotations about a "
             "second, non-parallel axis";
    }
    throw CalibError(CalibErrorKind::kUnidentifiable, msg.str());
  }
  const Eigen::Matrix<double, 6, 1> x = svd.solve(b);
  out.p_flange_tool_mm = x.head<3>();
  out.p_robot_pivot_mm = x.tail<3>() + p_mean;
  double sse = 0.0;
  for (const auto& F : T_robot_flange) {
    const double r = (F * out.p_flange_tool_mm - out.p_robot_pivot_mm).norm();
    out.residuals_mm.push_back(r);
    out.max_mm = std::max(out.max_mm, r);
    sse += r * r;
  }
  out.rms_mm = std::sqrt(sse / static_cast<double>(n));
  return out;
}

}  // namespace cellbench::calib
