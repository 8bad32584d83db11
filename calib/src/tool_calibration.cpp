#include "cellbench/calib/tool_calibration.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "cellbench/calib/calib_error.hpp"
#include "cellbench/calib/pose_checks.hpp"

namespace cellbench::calib {

ToolCalibrationResult calibrate_tool(std::span<const Eigen::Isometry3d> T_robot_flange,
                                     const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
                                     const Eigen::Isometry3d& T_tracker_robot) {
  check_pose_set(T_robot_flange, p_tracker_mm, 1);
  const auto n = static_cast<Eigen::Index>(T_robot_flange.size());
  const Eigen::Isometry3d T_robot_tracker = T_tracker_robot.inverse(Eigen::Isometry);

  // Tracker point in the robot base frame, then in the flange frame (R_i^T (y - p_i)): each pose
  // measures the tool offset directly, and the LS estimate is their mean.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Isometry3d& F = T_robot_flange[static_cast<std::size_t>(i)];
    const Eigen::Vector3d y_robot = T_robot_tracker * Eigen::Vector3d(p_tracker_mm.col(i));
    sum += F.linear().transpose() * (y_robot - F.translation());
  }
  ToolCalibrationResult out;
  out.p_flange_tool_mm = sum / static_cast<double>(n);

  double sse = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Isometry3d& F = T_robot_flange[static_cast<std::size_t>(i)];
    const Eigen::Vector3d r =
        Eigen::Vector3d(p_tracker_mm.col(i)) - T_tracker_robot * (F * out.p_flange_tool_mm);
    out.residual_vectors_mm.push_back(r);
    out.residuals_mm.push_back(r.norm());
    out.max_mm = std::max(out.max_mm, r.norm());
    sse += r.squaredNorm();
  }
  const double nd = static_cast<double>(n);
  out.rms_mm = std::sqrt(sse / nd);
  if (n > 1) {
    out.sigma_mm = std::sqrt(sse / (3.0 * nd - 3.0));
    // Cov(t) = sigma^2 (sum R_i^T R_i)^-1 = sigma^2 / N I (rigid transforms preserve isotropy).
    out.std_p_flange_tool_mm = Eigen::Vector3d::Constant(out.sigma_mm / std::sqrt(nd));
  }
  return out;
}

ToolCalibrationResult calibrate_tool_6dof(std::span<const Eigen::Isometry3d> T_robot_flange,
                                          const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
                                          std::span<const Eigen::Quaterniond> q_tracker_target,
                                          const Eigen::Isometry3d& T_tracker_robot) {
  if (q_tracker_target.size() != T_robot_flange.size()) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     "mismatched counts: " + std::to_string(T_robot_flange.size()) +
                         " flange poses but " + std::to_string(q_tracker_target.size()) +
                         " target orientations");
  }
  ToolCalibrationResult out = calibrate_tool(T_robot_flange, p_tracker_mm, T_tracker_robot);
  const Eigen::Matrix3d R_robot_tracker = T_tracker_robot.linear().transpose();
  std::vector<Eigen::Matrix3d> per_pose;
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < T_robot_flange.size(); ++i) {
    const Eigen::Quaterniond& q = q_tracker_target[i];
    const double norm = q.norm();
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3) {
      throw CalibError(CalibErrorKind::kInvalidInput, "pose " + std::to_string(i) +
                                                          ": target quaternion has norm " +
                                                          std::to_string(norm) + ", expected 1");
    }
    per_pose.push_back(T_robot_flange[i].linear().transpose() * R_robot_tracker *
                       q.normalized().toRotationMatrix());
    sum += per_pose.back();
  }
  // Chordal mean: the rotation nearest (Frobenius) to the sum.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  out.R_flange_tool = R;
  for (const Eigen::Matrix3d& Ri : per_pose) {
    out.rotation_residuals_deg.push_back(Eigen::AngleAxisd(R.transpose() * Ri).angle() * 180.0 /
                                         std::numbers::pi);
  }
  return out;
}

}  // namespace cellbench::calib
