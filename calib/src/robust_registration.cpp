#include "cellbench/calib/robust_registration.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <utility>

#include "cellbench/calib/calib_error.hpp"

namespace cellbench::calib {
namespace {

// Median of |r| for isotropic Gaussian noise with per-axis sigma 1 (chi distribution, 3 dof).
constexpr double kChi3Median = 1.5382;

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}

double weight_of(double u, const RobustRegistrationOptions& o) {
  if (o.loss == RobustLoss::kHuber) return u <= o.huber_k ? 1.0 : o.huber_k / u;
  if (u >= o.tukey_c) return 0.0;
  const double a = 1.0 - (u / o.tukey_c) * (u / o.tukey_c);
  return a * a;
}

// The order statistic LMedS minimises: the h-th smallest residual with h = max(n/2 + 1, 4), so it
// always includes a pair outside the 3-pair sample (for small n the plain median could be one of
// the sample's own zero residuals).
std::size_t lmeds_rank(std::size_t n) { return std::min(n, std::max<std::size_t>(n / 2 + 1, 4)); }

double order_statistic(std::vector<double> v, std::size_t h) {
  const auto kth = v.begin() + static_cast<std::ptrdiff_t>(h - 1);
  std::nth_element(v.begin(), kth, v.end());
  return *kth;
}

// Least median of squares over random minimal samples; returns the best transform.
Eigen::Isometry3d lmeds_start(const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                              const Eigen::Ref<const Eigen::Matrix3Xd>& y,
                              const RobustRegistrationOptions& o, double& best_median) {
  const Eigen::Index n = x.cols();
  const double inlier = std::clamp(1.0 - o.max_outlier_fraction, 1e-3, 1.0);
  const double p_good = inlier * inlier * inlier;
  int trials =
      p_good >= 1.0
          ? 1
          : static_cast<int>(std::ceil(std::log(1.0 - o.confidence) / std::log(1.0 - p_good)));
  trials = std::clamp(trials, 1, 100000);
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<Eigen::Index> pick(0, n - 1);
  Eigen::Isometry3d best = Eigen::Isometry3d::Identity();
  best_median = std::numeric_limits<double>::infinity();
  std::vector<double> r(static_cast<std::size_t>(n));
  int attempts = 0;
  for (int k = 0; k < trials && attempts < 20 * trials; ++attempts) {
    const Eigen::Index a = pick(rng);
    const Eigen::Index b = pick(rng);
    const Eigen::Index c = pick(rng);
    if (a == b || b == c || a == c) continue;
    Eigen::Matrix3d xs;
    Eigen::Matrix3d ys;
    xs << x.col(a), x.col(b), x.col(c);
    ys << y.col(a), y.col(b), y.col(c);
    Eigen::Isometry3d T;
    try {
      // A thin triangle gives a wild rotation; demand a well-spread sample.
      RegistrationOptions thin = o.registration;
      thin.collinear_tolerance = std::max(thin.collinear_tolerance, 1e-4);
      T = estimate_rigid_transform(xs, ys, Eigen::VectorXd(), thin).T_tracker_robot;
    } catch (const CalibError&) {
      continue;  // degenerate sample: draw again
    }
    ++k;
    for (Eigen::Index i = 0; i < n; ++i) {
      r[static_cast<std::size_t>(i)] = (y.col(i) - T * Eigen::Vector3d(x.col(i))).norm();
    }
    const double m = order_statistic(r, lmeds_rank(r.size()));
    if (m < best_median) {
      best_median = m;
      best = T;
    }
  }
  if (!std::isfinite(best_median)) {
    throw CalibError(CalibErrorKind::kDegenerate,
                     "no well-spread triple of robot points found for the robust start");
  }
  return best;
}

}  // namespace

RobustRegistrationResult register_points_robust(
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_robot_mm,
    const Eigen::Ref<const Eigen::Matrix3Xd>& p_tracker_mm,
    const RobustRegistrationOptions& options) {
  // The plain fit validates the input (counts, finiteness, degeneracy) and is the start without
  // RANSAC.
  RobustRegistrationResult out;
  static_cast<RegistrationResult&>(out) =
      register_points(p_robot_mm, p_tracker_mm, Eigen::VectorXd(), options.registration);
  const Eigen::Index n = p_robot_mm.cols();
  Eigen::Isometry3d T = out.T_tracker_robot;
  if (options.ransac_start && n > 3) {
    T = lmeds_start(p_robot_mm, p_tracker_mm, options, out.ransac_median_mm);
    // Refit on the h best pairs of the winning hypothesis (one least-trimmed-squares step), so the
    // start scale below is not taken from the minimal sample's zero residuals.
    const std::vector<double> r0 = residuals_mm(T, p_robot_mm, p_tracker_mm);
    const double cut = order_statistic(r0, lmeds_rank(r0.size()));
    std::vector<Eigen::Index> best;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (r0[static_cast<std::size_t>(i)] <= cut) best.push_back(i);
    }
    Eigen::Matrix3Xd xs(3, static_cast<Eigen::Index>(best.size()));
    Eigen::Matrix3Xd ys(3, xs.cols());
    for (std::size_t k = 0; k < best.size(); ++k) {
      xs.col(static_cast<Eigen::Index>(k)) = p_robot_mm.col(best[k]);
      ys.col(static_cast<Eigen::Index>(k)) = p_tracker_mm.col(best[k]);
    }
    try {
      T = estimate_rigid_transform(xs, ys, Eigen::VectorXd(), options.registration).T_tracker_robot;
    } catch (const CalibError&) {
      // The h best pairs are collinear: keep the minimal-sample hypothesis.
    }
  }

  Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  std::vector<double> r = residuals_mm(T, p_robot_mm, p_tracker_mm);
  double sigma = std::max(options.min_sigma_mm, median(r) / kChi3Median);
  for (int it = 0; it < options.max_iterations; ++it) {
    Eigen::VectorXd w_new(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      w_new(i) = weight_of(r[static_cast<std::size_t>(i)] / sigma, options);
    }
    out.iterations = it + 1;
    if ((w_new.array() > 0.0).count() < 3) break;  // keep the last usable weights
    // Horn takes positive weights only: zero-weight pairs are left out of the fit.
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (w_new(i) > 0.0) keep.push_back(i);
    }
    Eigen::Matrix3Xd xs(3, static_cast<Eigen::Index>(keep.size()));
    Eigen::Matrix3Xd ys(3, xs.cols());
    Eigen::VectorXd ws(xs.cols());
    for (std::size_t k = 0; k < keep.size(); ++k) {
      xs.col(static_cast<Eigen::Index>(k)) = p_robot_mm.col(keep[k]);
      ys.col(static_cast<Eigen::Index>(k)) = p_tracker_mm.col(keep[k]);
      ws(static_cast<Eigen::Index>(k)) = w_new(keep[k]);
    }
    T = estimate_rigid_transform(xs, ys, ws, options.registration).T_tracker_robot;
    r = residuals_mm(T, p_robot_mm, p_tracker_mm);
    const double change = (w_new - w).cwiseAbs().maxCoeff();
    w = w_new;
    // Rescale from the currently trusted pairs (weight > 0.5) so outliers do not inflate sigma.
    std::vector<double> trusted;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (w(i) > 0.5) trusted.push_back(r[static_cast<std::size_t>(i)]);
    }
    if (trusted.size() >= 3) sigma = std::max(options.min_sigma_mm, median(trusted) / kChi3Median);
    if (change < 1e-6) break;
  }

  // Hard rejection and a final unweighted fit on the inliers. The cut uses the inliers' RMS
  // scale sqrt(SSE / (3n - 6)), which is more efficient than the median (relative std ~1/sqrt(6n)
  // against ~1.4/sqrt(6n)); the inlier set is re-evaluated until it no longer changes, so a pair
  // cut by an early, too small scale comes back.
  std::vector<Eigen::Index> inliers;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (r[static_cast<std::size_t>(i)] / sigma <= options.reject_sigmas && w(i) > 0.0) {
      inliers.push_back(i);
    }
  }
  RegistrationResult fit;
  for (int pass = 0; pass < 20; ++pass) {
    if (inliers.size() < 3) {
      throw CalibError(CalibErrorKind::kDegenerate, "robust fit kept only " +
                                                        std::to_string(inliers.size()) +
                                                        " inlier pairs; at least 3 are needed");
    }
    Eigen::Matrix3Xd xs(3, static_cast<Eigen::Index>(inliers.size()));
    Eigen::Matrix3Xd ys(3, xs.cols());
    for (std::size_t k = 0; k < inliers.size(); ++k) {
      xs.col(static_cast<Eigen::Index>(k)) = p_robot_mm.col(inliers[k]);
      ys.col(static_cast<Eigen::Index>(k)) = p_tracker_mm.col(inliers[k]);
    }
    fit = register_points(xs, ys, Eigen::VectorXd(), options.registration);
    const double dof = 3.0 * static_cast<double>(inliers.size()) - 6.0;
    sigma = std::max(options.min_sigma_mm, dof > 0.0 ? std::sqrt(fit.sse_mm2 / dof) : 0.0);
    r = residuals_mm(fit.T_tracker_robot, p_robot_mm, p_tracker_mm);
    std::vector<Eigen::Index> next;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (r[static_cast<std::size_t>(i)] / sigma <= options.reject_sigmas) next.push_back(i);
    }
    if (next == inliers) break;
    inliers = std::move(next);
  }
  static_cast<RigidEstimate&>(out) = fit;
  out.max_mm = fit.max_mm;
  out.residuals_mm = r;
  out.sigma_mm = sigma;

  out.weights.assign(static_cast<std::size_t>(n), 0.0);
  std::size_t next = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (next < inliers.size() && inliers[next] == i) {
      out.weights[ui] = std::max(1e-12, weight_of(out.residuals_mm[ui] / out.sigma_mm, options));
      ++next;
      continue;
    }
    RejectedPair rej;
    rej.index = ui;
    rej.residual_mm = out.residuals_mm[ui];
    rej.sigmas = rej.residual_mm / out.sigma_mm;
    std::ostringstream why;
    why.precision(3);
    why << "residual " << rej.residual_mm << " mm = " << rej.sigmas << " sigma (sigma "
        << out.sigma_mm << " mm) exceeds the " << options.reject_sigmas << " sigma cut";
    if (rej.sigmas > 10.0) why << " (gross outlier: mis-associated sample or reflection?)";
    rej.reason = why.str();
    out.rejected.push_back(rej);
  }
  return out;
}

}  // namespace cellbench::calib
