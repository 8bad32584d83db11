#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cellbench/calib/point_registration.hpp"

namespace cellbench::calib {

/// M-estimator used by the reweighting loop.
enum class RobustLoss {
  kHuber,  ///< w = 1 for u <= k, k / u beyond (convex, safe from a poor start)
  kTukey,  ///< w = (1 - (u/c)^2)^2 for u < c, else 0 (redescending: gross outliers get weight 0)
};

/// u_i = |r_i| / sigma, where sigma is the per-axis noise scale estimated from the median residual
/// norm: for isotropic Gaussian noise |r| follows sigma * chi_3, whose median is 1.5382 sigma. The
/// tuning constants apply to that u (3-D residual norms, not 1-D residuals, hence larger values
/// than the 1-D textbook defaults 1.345 and 4.685: those times sqrt(3)).
struct RobustRegistrationOptions {
  RobustLoss loss = RobustLoss::kTukey;
  double huber_k = 2.33;
  double tukey_c = 8.11;
  /// Pairs with u above this after the reweighting are rejected and the transform is refitted on
  /// the rest. sqrt(chi2_3 at 99.9 %) = 4.03.
  double reject_sigmas = 4.03;
  /// Least-median-of-squares start: random minimal (3-pair) samples, as many as needed to draw one
  /// all-inlier sample with `confidence` at the `max_outlier_fraction` (52 at 50 %, 99.9 %).
  bool ransac_start = true;
  double max_outlier_fraction = 0.5;
  double confidence = 0.999;
  std::uint64_t seed = 1;
  int max_iterations = 30;  ///< reweighting iterations
  /// Floor for sigma (mm), so exact data does not divide by zero.
  double min_sigma_mm = 1e-6;
  RegistrationOptions registration;
};

/// A pair the robust fit rejected.
struct RejectedPair {
  std::size_t index = 0;     ///< 0-based, input order
  double residual_mm = 0.0;  ///< against the final transform
  double sigmas = 0.0;       ///< residual_mm / sigma_mm
  std::string reason;
};

struct RobustRegistrationResult : RegistrationResult {
  /// M-estimator weight of every pair at the final fit and scale (0 = rejected).
  std::vector<double> weights;
  std::vector<RejectedPair> rejected;
  /// Per-axis noise scale (mm) of the inliers, sqrt(SSE / (3n - 6)).
  double sigma_mm = 0.0;
  int iterations = 0;
  /// LMedS score (h-th smallest residual, h = max(n/2 + 1, 4)) of the best minimal-sample
  /// hypothesis (mm); 0 without a RANSAC start.
  double ransac_median_mm = 0.0;
};

/// Robust Horn registration: least-median-of-squares RANSAC start (optional), iteratively
/// reweighted Horn with Huber or Tukey weights and a MAD-type scale, then rejection of pairs beyond
/// `reject_sigmas` and a final plain Horn fit on the inliers. `rms_mm`, `max_mm`, `sse_mm2`
/// describe the inliers; `residuals_mm` covers every pair. Throws CalibError like register_points,
/// and kDegenerate when fewer than 3 non-collinear inliers remain.
[[nodiscard]] RobustRegistrationResult register_points_robust(
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
    const RobustRegistrationOptions& options = {});

}  // namespace cellbench::calib
