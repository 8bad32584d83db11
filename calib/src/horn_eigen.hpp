#pragma once
// Internal to cellbench::calib: the largest eigenpair of Horn's symmetric, traceless 4x4 matrix.

#include <Eigen/Core>

namespace cellbench::calib::detail {

struct LargestEigenpair {
  Eigen::Vector4d vector = Eigen::Vector4d::UnitX();  ///< unit eigenvector of lambda1
  double lambda1 = 0.0;                               ///< largest eigenvalue
  double lambda2 = 0.0;                               ///< second largest eigenvalue
  bool used_fallback = false;                         ///< true when the iterative solver ran
};

/// Closed-form path: Newton on the characteristic quartic from above the largest root (monotone
/// for a polynomial with real roots), the second root from the deflated cubic, the eigenvector as
/// the largest column of adj(N - lambda1 I). This is several times cheaper than a general 4x4
/// eigensolver, which matters for small calibrations solved at high rate. When the two largest
/// eigenvalues are close (vector ill-conditioned) or the check |(N - l I) v| fails, it falls back
/// to Eigen::SelfAdjointEigenSolver.
LargestEigenpair largest_eigenpair(const Eigen::Matrix4d& N);

/// Always the iterative solver (reference for tests).
LargestEigenpair largest_eigenpair_reference(const Eigen::Matrix4d& N);

}  // namespace cellbench::calib::detail
