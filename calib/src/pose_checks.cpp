#include "cellbench/calib/pose_checks.hpp"

#include <algorithm>
#include <string>

#include "cellbench/calib/calib_error.hpp"

namespace cellbench::calib {

void check_pose_set(std::span<const Eigen::Isometry3d> T_robot_flange,
                    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm, std::size_t min_poses) {
  if (static_cast<std::size_t>(p_tracker_mm.cols()) != T_robot_flange.size()) {
    throw CalibError(CalibErrorKind::kInvalidInput,
                     "mismatched counts: " + std::to_string(T_robot_flange.size()) +
                         " flange poses but " + std::to_string(p_tracker_mm.cols()) +
                         " tracker points");
  }
  if (T_robot_flange.size() < min_poses) {
    throw CalibError(CalibErrorKind::kInvalidInput, "at least " + std::to_string(min_poses) +
                                                        " poses are needed, got " +
                                                        std::to_string(T_robot_flange.size()));
  }
  for (std::size_t i = 0; i < T_robot_flange.size(); ++i) {
    const Eigen::Isometry3d& F = T_robot_flange[i];
    if (!F.matrix().allFinite()) {
      throw CalibError(CalibErrorKind::kInvalidInput,
                       "pose " + std::to_string(i) + ": flange pose is not finite (NaN or Inf)");
    }
    if ((F.linear().transpose() * F.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
        1e-6) {
      throw CalibError(CalibErrorKind::kInvalidInput,
                       "pose " + std::to_string(i) + ": flange rotation is not orthonormal");
    }
    if (!p_tracker_mm.col(static_cast<Eigen::Index>(i)).allFinite()) {
      throw CalibError(CalibErrorKind::kInvalidInput,
                       "pose " + std::to_string(i) + ": tracker point is not finite (NaN or Inf)");
    }
  }
}

double max_relative_rotation_rad(std::span<const Eigen::Isometry3d> T_robot_flange) {
  double worst = 0.0;
  if (T_robot_flange.empty()) return worst;
  const Eigen::Matrix3d R0t = T_robot_flange.front().linear().transpose();
  for (const Eigen::Isometry3d& F : T_robot_flange) {
    worst = std::max(worst, Eigen::AngleAxisd(R0t * F.linear()).angle());
  }
  return worst;
}

}  // namespace cellbench::calib
