#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <span>

namespace cellbench::calib {

/// Validates a set of flange poses with their tracker points, shared by the tool, joint and pivot
/// solvers: equal counts, at least `min_poses`, finite values, orthonormal rotations (|R^T R - I|
/// below 1e-6). Throws CalibError (kInvalidInput) naming the first bad pose.
void check_pose_set(std::span<const Eigen::Isometry3d> T_robot_flange,
                    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm, std::size_t min_poses);

/// Largest rotation angle (rad) of any pose relative to the first: 0 for pure translations.
[[nodiscard]] double max_relative_rotation_rad(std::span<const Eigen::Isometry3d> T_robot_flange);

}  // namespace cellbench::calib
