#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

namespace cellbench::cli {

/// Flange poses with tracker measurements of the tool point, read from CSV (via CsvTable):
/// columns x,y,z (mm), a,b,c (KUKA degrees), tracker_x,tracker_y,tracker_z (mm); optionally all
/// four of tracker_qw,tracker_qx,tracker_qy,tracker_qz (a 6-DoF target) and a positive `weight`.
struct PoseTable {
  std::vector<Eigen::Isometry3d> T_robot_flange;
  Eigen::Matrix3Xd p_tracker_mm;
  std::vector<Eigen::Quaterniond> q_tracker_target;  ///< empty without the quaternion columns
  Eigen::VectorXd weights;                           ///< empty without a weight column
  std::vector<std::size_t> lines;                    ///< source line of each pose
};

/// Throws CsvError naming file, line and column for a missing column, a malformed field, an
/// incomplete quaternion column set, a quaternion far from unit norm, or a non-positive weight.
PoseTable read_pose_table(const std::string& path);

}  // namespace cellbench::cli
