#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "cellbench/calib/point_registration.hpp"

namespace cellbench::calib {

/// Weighted, centred second moments of a set of point pairs (source x = robot, target y = tracker):
/// everything Horn's closed form needs. Built in one pass by the batch registration, and
/// incrementally by online accumulators, so both share one solver.
struct CentredMoments {
  std::size_t n = 0;
  double weight_sum = 0.0;
  Eigen::Vector3d mean_source = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_target = Eigen::Vector3d::Zero();
  /// cross(a, b) = sum_i w_i (x_ia - mean_source_a) (y_ib - mean_target_b): first index = source.
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
  /// sum_i w_i x'_i x'_i^T (centred source scatter).
  Eigen::Matrix3d source_scatter = Eigen::Matrix3d::Zero();
  /// sum_i w_i |y'_i|^2 (centred target).
  double target_sq = 0.0;
};

/// Solves the rotation by Horn's 4x4 symmetric matrix N (largest eigenvector = unit quaternion) and
/// the translation from the centroids. Throws CalibError for coincident or collinear sources.
[[nodiscard]] RigidEstimate solve_horn(const CentredMoments& moments,
                                       const RegistrationOptions& options = {});

}  // namespace cellbench::calib
