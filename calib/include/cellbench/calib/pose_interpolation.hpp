#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <span>

namespace cellbench::calib {

/// Pose between `a` (alpha = 0) and `b` (alpha = 1): linear in position, SLERP (shortest path) in
/// rotation, i.e. constant velocity between the two samples. alpha outside [0, 1] extrapolates.
[[nodiscard]] Eigen::Isometry3d interpolate_pose(const Eigen::Isometry3d& a,
                                                 const Eigen::Isometry3d& b, double alpha);

/// The pose of a stamped stream at time `t_s`, interpolated between the two neighbouring samples.
/// `stamps_s` must be strictly increasing and as long as `poses`. Returns nullopt when `t_s` lies
/// outside the stream or the neighbours are more than `max_gap_s` apart (a dropout: interpolating
/// across it would invent motion). Throws CalibError on mismatched sizes or unsorted stamps found
/// at the neighbours.
[[nodiscard]] std::optional<Eigen::Isometry3d> pose_at(std::span<const double> stamps_s,
                                                       std::span<const Eigen::Isometry3d> poses,
                                                       double t_s, double max_gap_s);

/// Position-only variant of pose_at for point streams (a single LED): linear interpolation.
[[nodiscard]] std::optional<Eigen::Vector3d> point_at(
    std::span<const double> stamps_s, const Eigen::Ref<const Eigen::Matrix3Xd>& points, double t_s,
    double max_gap_s);

}  // namespace cellbench::calib
